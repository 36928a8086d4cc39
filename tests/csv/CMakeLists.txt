imgiv_add_test(NAME test_csv_table SOURCES test_csv_table.cpp DEPENDS imgiv::csv LABELS csv)
# The readers of the dataset's tables in the modules that use the csv module.
if(TARGET imgiv::sim AND TARGET imgiv::vision)
  imgiv_add_test(NAME test_csv_dataset_readers SOURCES test_dataset_readers.cpp
                 DEPENDS imgiv::sim imgiv::vision LABELS csv sim vision)
endif()
