# The python tier: the flexjoint package against the tools (fj-sim's trace bit for bit,
# fj-dynamics' numbers, the same error messages), with Debian's python3-pytest.
if(NOT TARGET _flexjoint)
  return()
endif()
add_test(NAME python_flexjoint
  COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}
          --fj-sim $<TARGET_FILE:fj-sim> --fj-dynamics $<TARGET_FILE:fj-dynamics>
          --fj-sweep $<TARGET_FILE:fj-sweep> --work ${CMAKE_CURRENT_BINARY_DIR}/work)
set_tests_properties(python_flexjoint PROPERTIES LABELS python TIMEOUT 300
                     ENVIRONMENT "PYTHONPATH=${FJ_PYTHON_PACKAGE_DIR};FJ_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
fj_tier_needs(python _flexjoint fj-sim fj-dynamics fj-sweep)
