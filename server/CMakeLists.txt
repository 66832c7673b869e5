# The service's server side.

# The SQLite job queue: sweeps, jobs and their attempts. It links SQLite alone (no gRPC, no DEM).
add_library(pipeflow_job_store sqlite.cpp job_store.cpp)
target_include_directories(pipeflow_job_store PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pipeflow_job_store PUBLIC SQLite::SQLite3 PRIVATE pipeflow_common)

# Sweeps: reading a sweep file, expanding it into validated scenes, and the canonical scene hash.
add_library(pipeflow_sweep sweep.cpp)
target_include_directories(pipeflow_sweep PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pipeflow_sweep PUBLIC pipeflow_scene pipeflow_proto pipeflow_common)

# The statuses the server answers with, and the checks of each call's request before the store is asked
# (functions of the request alone: tests/fuzz drives them).
add_library(pipeflow_requests request_checks.cpp rpc_status.cpp)
target_include_directories(pipeflow_requests PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pipeflow_requests PUBLIC pipeflow_job_store pipeflow_sweep pipeflow_proto PRIVATE spdlog::spdlog)

# The gRPC services over the job store, and the server program. The run-file reader is for studies
# (the lognormal fit reads the stored result files); the server writes none.
add_library(pipeflow_service
  access.cpp
  coordinator.cpp
  field_rows.cpp
  job_messages.cpp
  live_view.cpp
  local_workers.cpp
  pipeflow_service.cpp
  result_file.cpp
  study.cpp
  study_fits.cpp
  worker_service.cpp)
target_include_directories(pipeflow_service PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pipeflow_service PUBLIC pipeflow_requests pipeflow_job_store pipeflow_sweep pipeflow_fits pipeflow_proto
                                       PRIVATE pipeflow_run_file pipeflow_common spdlog::spdlog)

# pipeflow-server --http: the status page over cpp-httplib (Debian's is a library, libcpp-httplib, built
# with OpenSSL for HTTPS; its pkg-config file gives the matching CPPHTTPLIB_* definitions). The page's
# HTML is built into the program, so that it needs no file beside it and nothing from the network.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
set(status_page_html ${CMAKE_CURRENT_BINARY_DIR}/status_page_html.cpp)
add_custom_command(
  OUTPUT ${status_page_html}
  COMMAND ${CMAKE_COMMAND} -DINPUT=${CMAKE_CURRENT_SOURCE_DIR}/status_page.html -DOUTPUT=${status_page_html}
          -DNAME=kStatusPageHtml -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_text.cmake
  DEPENDS status_page.html embed_text.cmake
  COMMENT "Embedding the status page"
  VERBATIM)
add_library(pipeflow_status_page status_page.cpp ${status_page_html})
target_include_directories(pipeflow_status_page PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pipeflow_status_page PUBLIC pipeflow_service PRIVATE PkgConfig::HTTPLIB)

add_executable(pipeflow-server main.cpp)
target_link_libraries(pipeflow-server
  PRIVATE pipeflow_service pipeflow_status_page pipeflow_common pipeflow_logging pipeflow_code_identity CLI11::CLI11)
set_target_properties(pipeflow-server PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

# The paper's laws fitted to a study's points (Eigen's Levenberg-Marquardt); numerics only.
add_library(pipeflow_fits fits.cpp)
target_include_directories(pipeflow_fits PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pipeflow_fits PUBLIC Eigen3::Eigen)
