# The docs' measured tables against their results files (docs/results/, tools/docs/fill_tables.py):
# the repository's docs as they are, and the checker on copies with a number changed.
add_test(NAME fj_docs_tables
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tools/docs/fill_tables.py --check)
add_test(NAME fj_docs_tables_check_fails
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/fill_tables_test.py ${PROJECT_SOURCE_DIR})
set_tests_properties(fj_docs_tables fj_docs_tables_check_fails PROPERTIES LABELS "unit;docs")
# This build's fj-sim against the committed results of the short producers (about 3 CPU-s).
if(TARGET fj-sim)
  add_test(NAME fj_docs_results_current
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/results_current_test.py
                   ${PROJECT_SOURCE_DIR} $<TARGET_FILE_DIR:fj-sim>)
  set_tests_properties(fj_docs_results_current PROPERTIES LABELS "closed_loop;docs")
  fj_tier_needs(closed_loop fj-sim)
endif()
