imgiv_add_test(NAME test_estimator_marginalization SOURCES test_marginalization.cpp
               DEPENDS imgiv::estimator imgiv::sim LABELS estimator)
imgiv_add_test(NAME test_estimator_sim SOURCES test_estimator_sim.cpp
               DEPENDS imgiv::estimator imgiv::sim LABELS estimator)
imgiv_add_test(NAME test_estimator_integrity SOURCES test_estimator_integrity.cpp
               DEPENDS imgiv::estimator imgiv::sim LABELS estimator)
imgiv_add_test(NAME test_estimator_images SOURCES test_estimator_images.cpp
               DEPENDS imgiv::estimator imgiv::sim LABELS estimator vision)
imgiv_add_test(NAME test_estimator_landmark_behind SOURCES test_estimator_landmark_behind.cpp
               DEPENDS imgiv::estimator imgiv::sim LABELS estimator vision)
imgiv_add_test(NAME test_gnss_error_states SOURCES test_gnss_error_states.cpp
               DEPENDS imgiv::estimator LABELS estimator)
imgiv_add_test(NAME test_gnss_error_model SOURCES test_gnss_error_model.cpp
               DEPENDS imgiv::estimator imgiv::sim LABELS estimator)
