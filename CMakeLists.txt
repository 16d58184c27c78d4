cmake_minimum_required(VERSION 3.18...3.31)
project(ompl_improved_astar LANGUAGES CXX)

if (NOT SKBUILD)
  message(WARNING "Build with pip: `pip install nanobind scikit-build-core[pyproject]` then `pip install --no-build-isolation -ve .`")
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(Python 3.10 REQUIRED COMPONENTS Interpreter Development.Module OPTIONAL_COMPONENTS Development.SABIModule)
find_package(nanobind CONFIG REQUIRED)

# the core's units (src/cpp): one concept each; bindings.cpp is the Python glue
set(CORE_SOURCES
  src/cpp/grid_view.cpp
  src/cpp/line_of_sight.cpp
  src/cpp/astar.cpp
  src/cpp/jps.cpp
  src/cpp/prune.cpp
  src/cpp/bspline.cpp
  src/cpp/smooth.cpp
  src/cpp/inflate.cpp
  src/cpp/clearance.cpp
  src/cpp/taut.cpp
  src/cpp/polyanya.cpp
  src/cpp/metrics.cpp
  src/cpp/bindings.cpp
)
nanobind_add_module(_core STABLE_ABI NB_STATIC ${CORE_SOURCES})
target_include_directories(_core PRIVATE src/cpp)
target_compile_options(_core PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-O3 -Wall -Wextra -ffp-contract=off>)  # no FMA: bit-identical to NumPy
install(TARGETS _core LIBRARY DESTINATION ompl_improved_astar)
# the bundled maps travel inside the package (ompl_improved_astar/maps)
install(DIRECTORY maps/ DESTINATION ompl_improved_astar/maps FILES_MATCHING PATTERN "*.map" PATTERN "*.yaml" PATTERN "*.pgm" PATTERN "*.png")
