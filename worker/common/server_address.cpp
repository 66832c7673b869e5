#include "server_address.h"

#include <algorithm>
#include <cctype>

namespace pipeflow {

namespace {
bool is_digits(const std::string& text) {
  return !text.empty() && std::all_of(text.begin(), text.end(), [](unsigned char c) { return std::isdigit(c); });
}
}  // namespace

std::string address_with_port(const std::string& given, PortZero port_zero) {
  const std::string example = " (e.g. " + kDefaultServerAddress + ")";
  if (given.starts_with("unix:")) return given;  // a Unix socket: gRPC's own syntax, no port
  if (const auto scheme = given.find("://"); scheme != std::string::npos)
    throw ServerAddressError("'" + given + "' has a scheme (" + given.substr(0, scheme + 3) +
                             "): give HOST:PORT alone" + example + "; the programs speak gRPC, with TLS by --tls-ca");
  if (given.empty() || std::any_of(given.begin(), given.end(), [](unsigned char c) { return std::isspace(c); }))
    throw ServerAddressError("'" + given + "' is not an address: give HOST:PORT" + example);

  std::string host, port;
  if (given.starts_with('[')) {  // [IPV6] or [IPV6]:PORT
    const auto close = given.find(']');
    if (close == std::string::npos || close == 1 || (close + 1 < given.size() && given[close + 1] != ':'))
      throw ServerAddressError("'" + given + "' is not an address: an IPv6 one is written [ADDRESS]:PORT, e.g. [::1]:" +
                               std::to_string(kDefaultServerPort));
    host = given.substr(0, close + 1);
    if (close + 1 == given.size()) return host + ":" + std::to_string(kDefaultServerPort);
    port = given.substr(close + 2);
  } else {
    const auto colon = given.find(':');
    if (colon == std::string::npos) return given + ":" + std::to_string(kDefaultServerPort);
    if (given.find(':', colon + 1) != std::string::npos)
      throw ServerAddressError("'" + given + "' is not an address: an IPv6 one is written in brackets, [ADDRESS]:PORT, "
                               "e.g. [::1]:" + std::to_string(kDefaultServerPort));
    host = given.substr(0, colon);
    port = given.substr(colon + 1);
    if (host.empty()) throw ServerAddressError("'" + given + "' names no host: give HOST:PORT" + example);
  }
  const int lowest = port_zero == PortZero::allowed ? 0 : 1;
  if (!is_digits(port) || port.size() > 5 || std::stoi(port) < lowest || std::stoi(port) > 65535)
    throw ServerAddressError("'" + given + "': the port must be a number from " + std::to_string(lowest) +
                             " to 65535, or left out for " + std::to_string(kDefaultServerPort));
  return host + ":" + port;
}

}  // namespace pipeflow
