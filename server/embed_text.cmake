# Writes OUTPUT, a C++ source that defines pipeflow::server::NAME (a const char* const) as the text of
# INPUT: how the status page's HTML is built into pipeflow-server (server/CMakeLists.txt).
#   cmake -DINPUT=FILE -DOUTPUT=FILE.cpp -DNAME=kName -P embed_text.cmake
file(READ "${INPUT}" text)
set(delimiter "embedded_text")  # at most 16 characters
string(FIND "${text}" ")${delimiter}\"" clash)
if(NOT clash EQUAL -1)
  message(FATAL_ERROR "${INPUT} holds ')${delimiter}\"', which ends the raw string it is embedded in")
endif()
file(WRITE "${OUTPUT}.tmp" "// Generated from ${INPUT} by server/embed_text.cmake.\n"
                           "namespace pipeflow::server {\n"
                           "extern const char* const ${NAME};\n"
                           "const char* const ${NAME} = R\"${delimiter}(${text})${delimiter}\";\n"
                           "}  // namespace pipeflow::server\n")
file(RENAME "${OUTPUT}.tmp" "${OUTPUT}")
