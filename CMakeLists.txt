cmake_minimum_required(VERSION 3.24)
project(lbmix VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Particle-resolved simulation of dense solid-liquid suspensions (LBM + IBM + hard spheres)")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(LBMIX_NATIVE "Compile for the build machine's CPU (-march=native)" ON)
option(LBMIX_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(LBMIX_BUILD_TESTS "Build the GoogleTest unit tests" ON)
option(LBMIX_BUILD_APPS "Build the lbmix command" ON)

include(GNUInstallDirs)

find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)

# Warnings and optimisation flags are set per target through this interface library, so that
# consumers of the installed package do not inherit them.
add_library(lbmix_options INTERFACE)
target_compile_options(lbmix_options INTERFACE -Wall -Wextra -Wpedantic)
if(LBMIX_NATIVE)
  target_compile_options(lbmix_options INTERFACE $<$<CONFIG:Release,RelWithDebInfo>:-march=native>)
endif()
if(LBMIX_SANITIZE)
  target_compile_options(lbmix_options INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                                                 -fno-sanitize-recover=undefined)
  target_link_options(lbmix_options INTERFACE -fsanitize=address,undefined)
endif()
install(TARGETS lbmix_options EXPORT lbmixTargets)

# One library per folder; each exports lbmix::<name>.
function(lbmix_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(lbmix_${name} ${ARG_SOURCES})
  add_library(lbmix::${name} ALIAS lbmix_${name})
  set_target_properties(lbmix_${name} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME lbmix_${name})
  target_include_directories(lbmix_${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(lbmix_${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE lbmix_options ${ARG_PRIVATE_DEPS})
  install(TARGETS lbmix_${name} EXPORT lbmixTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()

set(LBMIX_LIBRARIES "lbm;ibm;particles;coupling" CACHE STRING "Libraries to build (all by default)")
# coupling joins the other three (and the lbmix command needs coupling).
if("coupling" IN_LIST LBMIX_LIBRARIES)
  foreach(dep lbm ibm particles)
    if(NOT dep IN_LIST LBMIX_LIBRARIES)
      message(FATAL_ERROR "LBMIX_LIBRARIES = '${LBMIX_LIBRARIES}': coupling needs ${dep} too")
    endif()
  endforeach()
endif()
foreach(lib ${LBMIX_LIBRARIES})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${lib}/CMakeLists.txt)
    add_subdirectory(${lib})
  endif()
endforeach()

if(LBMIX_BUILD_APPS AND "coupling" IN_LIST LBMIX_LIBRARIES)
  add_subdirectory(apps)
endif()

if(LBMIX_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/validation/CMakeLists.txt)
    add_subdirectory(validation)
  endif()
endif()

# Package config so that another CMake project can find_package(lbmix).
include(CMakePackageConfigHelpers)
install(EXPORT lbmixTargets NAMESPACE lbmix:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lbmix)
configure_package_config_file(cmake/lbmixConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/lbmixConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lbmix)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/lbmixConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/lbmixConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/lbmixConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lbmix)
