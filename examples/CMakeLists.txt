# A consumer of the installed clunk package: cmake -S examples -B build-ex -DCMAKE_PREFIX_PATH=<prefix>.
cmake_minimum_required(VERSION 3.25)
project(clunk_example LANGUAGES CXX)

find_package(clunk 0.1 REQUIRED)

add_executable(paper_events paper_events.cpp)
target_link_libraries(paper_events PRIVATE clunk::clunk)
