# The integrity monitor (paper section III; docs/architecture.md, "Integrity"). Knows only
# core/: blocks of rows of the linear system, never sensors' physics or the estimator.
find_package(Boost REQUIRED)
imgiv_package_dependency(Boost)
imgiv_add_module(NAME integrity
  SOURCES
    src/risk_allocation.cpp
    src/fused_analysis.cpp
    src/fault_detection.cpp
    src/protection_level.cpp
    src/exclusion.cpp
    src/paper_mode.cpp
    src/integrity_monitor.cpp
    src/fault_subspace.cpp
    src/all_rows_subspace.cpp
    src/row_split.cpp
    src/solution_separation.cpp
    src/separation_protection_level.cpp
    src/separation_exclusion.cpp
    src/row_group_subspace.cpp
    src/persisting_fault.cpp
  DEPENDS imgiv::core Boost::headers)
