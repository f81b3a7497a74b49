# Builds SeatSuspension's binary from the FMU's sources/ folder on any
# platform with CMake (fmpy.build.build_platform_binary uses its own
# CMakeLists and the same list):
#   cmake -S sources -B build && cmake --build build
# The C sources are those modelDescription.xml lists in <SourceFiles> (FMI
# 2.0), or in the FMI 3.0 FMU those of sources/buildDescription.xml, which
# build_fmu.py generates from the same list: read here so that the two
# cannot disagree.
cmake_minimum_required(VERSION 3.15)
project(SeatSuspension C)

if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/buildDescription.xml")
  file(READ "${CMAKE_CURRENT_SOURCE_DIR}/buildDescription.xml" SOURCE_FILES_XML)
  string(REGEX MATCHALL "<SourceFile name=\"[^\"]+\"" SOURCE_FILE_TAGS "${SOURCE_FILES_XML}")
else()
  file(READ "${CMAKE_CURRENT_SOURCE_DIR}/../modelDescription.xml" MODEL_DESCRIPTION)
  string(REGEX MATCH "<SourceFiles>.*</SourceFiles>" SOURCE_FILES_XML "${MODEL_DESCRIPTION}")
  string(REGEX MATCHALL "<File name=\"[^\"]+\"" SOURCE_FILE_TAGS "${SOURCE_FILES_XML}")
endif()
set(SOURCES "")
foreach(tag IN LISTS SOURCE_FILE_TAGS)
  string(REGEX REPLACE "<(Source)?File name=\"([^\"]+)\"" "\\2" name "${tag}")
  list(APPEND SOURCES "${CMAKE_CURRENT_SOURCE_DIR}/${name}")
endforeach()
if(NOT SOURCES)
  message(FATAL_ERROR "no source files listed in ${CMAKE_CURRENT_SOURCE_DIR}/buildDescription.xml or ../modelDescription.xml")
endif()

add_library(SeatSuspension SHARED ${SOURCES})
set_target_properties(SeatSuspension PROPERTIES PREFIX "" C_STANDARD 99 C_VISIBILITY_PRESET hidden)
target_include_directories(SeatSuspension PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# No fused multiply-add contraction (C_STANDARD 99 means gnu99, which
# contracts wherever the target has FMA): the results then round as the
# shipped binaries' do. MSVC does not contract unless told to (/fp:contract).
if(CMAKE_C_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(SeatSuspension PRIVATE -ffp-contract=off)
endif()
find_package(Threads REQUIRED) # the handle registry's mutex
target_link_libraries(SeatSuspension PRIVATE Threads::Threads)
if(NOT MSVC)
  target_link_libraries(SeatSuspension PRIVATE m)
endif()
