# Study programs: each links the library and nothing of the CLI. Their scripts build them on demand.
add_executable(study_two_spheres two_spheres/force_separation.cpp)
target_link_libraries(study_two_spheres PRIVATE oedo_core CLI11::CLI11)
