# imgiv::csv — the strict reader of the datasets' numeric CSV tables (the C++ standard library only).
imgiv_add_module(NAME csv
  SOURCES
    src/csv_table.cpp)
