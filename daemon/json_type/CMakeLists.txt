# fdm_json_type: the name of a JSON value's type for messages ("a string", "an integer"), one
# wording for the configuration file's mistakes and the API's refused requests.
find_package(nlohmann_json 3 REQUIRED)
add_library(fdm_json_type STATIC src/json_type_name.cc)
target_include_directories(fdm_json_type PUBLIC include)
target_link_libraries(fdm_json_type PUBLIC nlohmann_json::nlohmann_json PRIVATE fdm_warnings)
