imgiv_add_test(NAME test_integrity
  SOURCES test_risk_allocation.cpp test_fused_analysis.cpp test_paper_mode.cpp test_monte_carlo.cpp
          test_exclusion_loop.cpp test_scaling.cpp test_fault_subspace.cpp test_all_rows_subspace.cpp
          test_solution_separation.cpp test_row_group_subspace.cpp test_separation_exclusion.cpp
          test_persisting_fault.cpp
  DEPENDS imgiv::integrity LABELS integrity)
target_include_directories(test_integrity PRIVATE ${PROJECT_SOURCE_DIR}/tests/core)
