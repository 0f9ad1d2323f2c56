# SQLite registry of covers and marks (SQLiteCpp), records stored as CBOR (nlohmann_json).
find_package(SQLiteCpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
target_sources(knotmark_knotmark PRIVATE
  record_cbor.cpp
  registry.cpp)
target_link_libraries(knotmark_knotmark PRIVATE SQLiteCpp)
knotmark_header_only(knotmark_knotmark nlohmann_json::nlohmann_json)
