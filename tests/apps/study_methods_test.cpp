// The study's method table: a new method is one entry. Adding a learned mapping fitted on
// nearest-neighbour pairs to the table gives it its stages (its fit, and zero-shot plus
// fine-tuning on both tasks), waiting for what they read, and changes no other stage.
#include "study.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace armxfer::study {
// The UNN stages are compiled with the program (unn_N_M.cpp); the plan names them and runs none.
template <>
void unn_source_reach_stage<2, 3>(const UnnStageJob&) { throw std::logic_error("not run by the plan"); }
template <>
void unn_source_push_stage<2, 3>(const UnnStageJob&) { throw std::logic_error("not run by the plan"); }
template <>
void unn_align_stage<2, 3>(const UnnStageJob&) { throw std::logic_error("not run by the plan"); }
template <>
void unn_transfer_stage<2, 3>(const UnnStageJob&, StudyTask) { throw std::logic_error("not run by the plan"); }
}  // namespace armxfer::study

using namespace armxfer;
using namespace armxfer::study;

namespace {

std::map<std::string, Study<2, 3>::PlannedStage> plan_of(std::span<const MethodSpec> methods) {
  StudyArgs a;
  a.quick = true;
  a.plan = true;
  a.out = std::filesystem::temp_directory_path() / "armxfer-study-methods-test";  // nothing is written
  Study<2, 3> study(a, methods);
  std::map<std::string, Study<2, 3>::PlannedStage> out;
  for (auto& s : study.planned_stages()) out.emplace(s.name, std::move(s));
  return out;
}

bool waits_for(const Study<2, 3>::PlannedStage& s, const std::string& dep) {
  return std::find(s.after.begin(), s.after.end(), dep) != s.after.end();
}

}  // namespace

TEST_CASE("a method added to the study's table gets its stages and changes no other", "[apps][study]") {
  std::vector<MethodSpec> extended(method_table.begin(), method_table.end());
  extended.push_back({Method{8}, "nearest", "nearest-neighbour aligned, pair + cycle", MappingKind::learned,
                      Alignment::nearest});
  const auto base = plan_of(method_table);
  const auto more = plan_of(extended);
  for (int s = 1; s <= StudyConfig::quick().seeds; ++s) {
    const std::string seed = "-s" + std::to_string(s);
    REQUIRE(more.count("map-nearest" + seed));
    CHECK(waits_for(more.at("map-nearest" + seed), "record" + seed));
    for (const char* task : {"reach", "push"}) {
      const std::string x = std::string("xfer-") + task + "-nearest" + seed;
      REQUIRE(more.count(x));
      CHECK(waits_for(more.at(x), "map-nearest" + seed));
      CHECK(waits_for(more.at(x), std::string(task) == "reach" ? "reach-src" + seed : "push-src" + seed));
    }
    // The fit differs from the time-aligned one only in its pairing.
    CHECK(more.at("map-nearest" + seed).key != more.at("map-time" + seed).key);
  }
  CHECK(more.size() == base.size() + 3 * std::size_t(StudyConfig::quick().seeds));
  for (const auto& [name, stage] : base) {
    REQUIRE(more.count(name));
    CHECK(more.at(name).key == stage.key);
  }
}

TEST_CASE("the study refuses a method table with a repeated name or number", "[apps][study]") {
  std::vector<MethodSpec> twice(method_table.begin(), method_table.end());
  twice.push_back({Method{9}, "time", "again", MappingKind::learned});
  StudyArgs a;
  a.plan = true;
  CHECK_THROWS_WITH((Study<2, 3>(a, twice)), Catch::Contains("time") && Catch::Contains("repeats"));
  std::vector<MethodSpec> same_id(method_table.begin(), method_table.end());
  same_id.push_back({Method::dtw, "dtw2", "again", MappingKind::learned});
  CHECK_THROWS_WITH((Study<2, 3>(a, same_id)), Catch::Contains("dtw2"));
}

TEST_CASE("the study's learned methods fit with the presets fit-mapping offers", "[apps][study]") {
  // The default study: its shared settings are MappingConfig{} with the study's epochs and
  // restarts, as Study builds them without --set mapping.*.
  const StudyConfig s;
  MappingConfig shared;
  shared.epochs = s.mapping_epochs;
  shared.restarts = s.mapping_restarts;
  auto same = [](MappingConfig a, MappingConfig b) {
    a.seed = b.seed = 0;
    return to_text(a, "mapping") == to_text(b, "mapping");
  };
  CHECK(same(method_mapping_config(method_spec(Method::kinematic), shared, s, 3), MappingConfig::kinematic()));
  CHECK(same(method_mapping_config(method_spec(Method::time), shared, s, 3), MappingConfig::pair_cycle()));
  CHECK(same(method_mapping_config(method_spec(Method::dtw), shared, s, 3), MappingConfig::pair_cycle()));
  CHECK(method_mapping_config(method_spec(Method::kinematic), shared, s, 3).seed == 3);
  CHECK(same(MappingConfig::preset("kinematic"), MappingConfig::kinematic()));
  CHECK(same(MappingConfig::preset("pair-cycle"), MappingConfig::pair_cycle()));
  CHECK_THROWS_WITH(MappingConfig::preset("best"), Catch::Contains("\"best\"") && Catch::Contains("pair-cycle"));
  CHECK_NOTHROW(MappingConfig::kinematic().validate());
  CHECK_NOTHROW(MappingConfig::pair_cycle().validate());
}
