imgiv_add_test(NAME test_integrity_statistics SOURCES test_statistics.cpp test_risk_allocation.cpp
               DEPENDS imgiv::integrity LABELS integrity)
