imgiv_add_test(NAME test_integrity_statistics SOURCES test_risk_allocation.cpp
               DEPENDS imgiv::integrity LABELS integrity)
imgiv_add_test(NAME test_integrity_fused SOURCES test_fused_analysis.cpp
               DEPENDS imgiv::integrity LABELS integrity)
target_include_directories(test_integrity_fused PRIVATE ${PROJECT_SOURCE_DIR}/tests/core)
imgiv_add_test(NAME test_integrity_paper_mode SOURCES test_paper_mode.cpp
               DEPENDS imgiv::integrity LABELS integrity)
target_include_directories(test_integrity_paper_mode PRIVATE ${PROJECT_SOURCE_DIR}/tests/core)
imgiv_add_test(NAME test_integrity_monte_carlo SOURCES test_monte_carlo.cpp
               DEPENDS imgiv::integrity LABELS integrity)
target_include_directories(test_integrity_monte_carlo PRIVATE ${PROJECT_SOURCE_DIR}/tests/core)
imgiv_add_test(NAME test_integrity_exclusion SOURCES test_exclusion_loop.cpp
               DEPENDS imgiv::integrity LABELS integrity)
target_include_directories(test_integrity_exclusion PRIVATE ${PROJECT_SOURCE_DIR}/tests/core)
imgiv_add_test(NAME test_integrity_scaling SOURCES test_scaling.cpp
               DEPENDS imgiv::integrity LABELS integrity)
target_include_directories(test_integrity_scaling PRIVATE ${PROJECT_SOURCE_DIR}/tests/core)
imgiv_add_test(NAME test_integrity_fault_subspace SOURCES test_fault_subspace.cpp
               DEPENDS imgiv::integrity LABELS integrity)
target_include_directories(test_integrity_fault_subspace PRIVATE ${PROJECT_SOURCE_DIR}/tests/core)
imgiv_add_test(NAME test_integrity_all_rows_subspace SOURCES test_all_rows_subspace.cpp
               DEPENDS imgiv::integrity LABELS integrity)
target_include_directories(test_integrity_all_rows_subspace PRIVATE ${PROJECT_SOURCE_DIR}/tests/core)
imgiv_add_test(NAME test_integrity_solution_separation SOURCES test_solution_separation.cpp
               DEPENDS imgiv::integrity LABELS integrity)
target_include_directories(test_integrity_solution_separation PRIVATE ${PROJECT_SOURCE_DIR}/tests/core)
imgiv_add_test(NAME test_integrity_row_group_subspace SOURCES test_row_group_subspace.cpp
               DEPENDS imgiv::integrity LABELS integrity)
target_include_directories(test_integrity_row_group_subspace PRIVATE ${PROJECT_SOURCE_DIR}/tests/core)
imgiv_add_test(NAME test_integrity_separation_exclusion SOURCES test_separation_exclusion.cpp
               DEPENDS imgiv::integrity LABELS integrity)
target_include_directories(test_integrity_separation_exclusion PRIVATE ${PROJECT_SOURCE_DIR}/tests/core)
imgiv_add_test(NAME test_integrity_persisting_fault SOURCES test_persisting_fault.cpp
               DEPENDS imgiv::integrity LABELS integrity)
target_include_directories(test_integrity_persisting_fault PRIVATE ${PROJECT_SOURCE_DIR}/tests/core)
