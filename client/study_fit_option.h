#pragma once
// The --fit option of study and plot: the names of the paper's laws that GetStudy fits.
#include <string>
#include <utility>
#include <vector>

#include "cli_choice.h"
#include "pipeflow/v1/service.pb.h"

namespace pipeflow::client {

inline const std::vector<std::pair<std::string, v1::StudyFit>>& study_fit_names() {
  static const std::vector<std::pair<std::string, v1::StudyFit>> names{{"beverloo", v1::BEVERLOO},
                                                                       {"helix", v1::HELIX},
                                                                       {"helix-beverloo", v1::HELIX_BEVERLOO},
                                                                       {"jamming", v1::JAMMING},
                                                                       {"lognormal", v1::LOGNORMAL},
                                                                       {"textures", v1::TEXTURES}};
  return names;
}

inline std::string study_fit_name(v1::StudyFit fit) {
  for (const auto& [name, value] : study_fit_names())
    if (value == fit) return name;
  return v1::StudyFit_Name(fit);
}

inline CLI::Option* add_study_fit_option(CLI::App& command, v1::StudyFit& target, const std::string& description) {
  return add_choice_option<v1::StudyFit>(command, "--fit", study_fit_names(), target, description);
}

}  // namespace pipeflow::client
