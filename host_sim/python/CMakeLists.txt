# The `flexjoint` Python package in the build tree: <build>/python/flexjoint/ holds __init__.py
# and the compiled _flexjoint module, so `PYTHONPATH=<build>/python python3 -c "import flexjoint"`
# works after the build (docs/python.md). Debian: pybind11-dev, python3-dev, python3-numpy.
# The system's Python (Debian's numpy and pybind11 are built for it), not one earlier on PATH.
if(EXISTS /usr/bin/python3 AND NOT Python3_EXECUTABLE)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module)
if(NOT Python3_Development.Module_FOUND)
  fj_missing_package(Python3-dev python3-dev python "the flexjoint Python package and the python tier")
  return()
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 CONFIG QUIET)
if(NOT pybind11_FOUND)
  fj_missing_package(pybind11 pybind11-dev python "the flexjoint Python package and the python tier")
  return()
endif()

# The module links the tools' static libraries: they are compiled position-independent.
set_target_properties(fj_sim fj_sim_chains fj_robots PROPERTIES POSITION_INDEPENDENT_CODE ON)
if(TARGET fj_canopen_eds)  # fj_sim's bus-file and EDS readers (hardware.cia402_boot_bus)
  set_target_properties(fj_canopen_eds PROPERTIES POSITION_INDEPENDENT_CODE ON)
endif()

set(fj_python_dir ${PROJECT_BINARY_DIR}/python/flexjoint)
pybind11_add_module(_flexjoint flexjoint_module.cpp)
target_link_libraries(_flexjoint PRIVATE fj_sim fj_sim_chains fj_warnings)
set_target_properties(_flexjoint PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${fj_python_dir})
# The pure-Python half, copied beside it at every build (edits to the source take effect).
add_custom_command(TARGET _flexjoint POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/flexjoint/__init__.py ${fj_python_dir}/__init__.py)
set(FJ_PYTHON_PACKAGE_DIR ${PROJECT_BINARY_DIR}/python CACHE INTERNAL "where `import flexjoint` finds the package")
