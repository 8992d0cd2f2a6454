# A consumer of the installed seapkm CMake package:
#   cmake -S examples/cpp -B build/example -DCMAKE_PREFIX_PATH="<seapkm prefix>;<Eigen prefix>"
cmake_minimum_required(VERSION 3.18)
project(seapkm_control_loop_example LANGUAGES CXX)

find_package(seapkm 0.1 CONFIG REQUIRED)

add_executable(control_loop main.cpp)
target_link_libraries(control_loop PRIVATE seapkm::seapkm)
