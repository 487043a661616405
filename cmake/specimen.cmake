# specimen: the paper's specimen (MODEL section 4): HCP agglomerate template, seeded random helpers,
# exo-sphere packing by radius expansion, replacement by agglomerates with bonds.
add_library(crumble_specimen STATIC
  ${PROJECT_SOURCE_DIR}/src/specimen/hcp_template.cpp
  ${PROJECT_SOURCE_DIR}/src/specimen/exo_packing.cpp
  ${PROJECT_SOURCE_DIR}/src/specimen/specimen.cpp
  ${PROJECT_SOURCE_DIR}/src/specimen/specimen_csv.cpp)
target_link_libraries(crumble_specimen PUBLIC crumble_core)

if(CRUMBLE_TESTS)
  crumble_test(test_specimen SOURCES ${PROJECT_SOURCE_DIR}/tests/property/test_specimen.cpp
               LIBS crumble_specimen)
endif()
