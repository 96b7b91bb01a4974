// A stage is claimed while it is built: a second builder of the same stage, another thread here
// as another process would be, waits, is told who holds it, and reuses the finished stage.
#include "stages.hpp"

#include "../io/temp_dir.hpp"

#include <catch2/catch.hpp>

#include <atomic>
#include <chrono>
#include <fstream>
#include <thread>

using namespace armxfer;
using namespace armxfer::study;
namespace fs = std::filesystem;

namespace {
void write_number(const fs::path& dir, int v) { std::ofstream(dir / "value.txt") << v; }
int read_number(const Stage& st) {
  int v = -1;
  std::ifstream(st / "value.txt") >> v;
  return v;
}
}  // namespace

TEST_CASE("a second builder of a claimed stage waits for it and reuses it", "[apps][stages]") {
  const io_test::TempDir tmp;
  const Stage st = make_stage(tmp.path(), "demo", "config");
  std::atomic<bool> first_building{false}, release_first{false};
  std::atomic<int> builds{0};
  std::string waited_for;
  std::thread first([&] {
    build_stage(st, "config", [&](const fs::path& dir) {
      ++builds;
      first_building = true;
      while (!release_first) std::this_thread::sleep_for(std::chrono::milliseconds(5));
      write_number(dir, 41);
    });
  });
  while (!first_building) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  std::thread second([&] {
    build_stage(
        st, "config",
        [&](const fs::path& dir) {
          ++builds;
          write_number(dir, 42);
        },
        [&](const std::string& holder) {
          waited_for = holder;
          release_first = true;  // let the first finish only once the second is waiting
        });
  });
  first.join();
  second.join();
  CHECK(builds == 1);
  CHECK(read_number(st) == 41);
  CHECK(waited_for == "process " + claim_holder_name());
  CHECK(st.done());
  CHECK(!fs::exists(st.dir.string() + ".lock"));  // a finished stage leaves no claim behind
  for (const auto& e : fs::directory_iterator(tmp.path())) CHECK(e.path() == st.dir);
}

TEST_CASE("a claim left by a builder that failed is free, and the next one builds", "[apps][stages]") {
  const io_test::TempDir tmp;
  const Stage st = make_stage(tmp.path(), "demo", "config");
  CHECK_THROWS_WITH(build_stage(st, "config", [](const fs::path&) { throw std::runtime_error("boom"); }),
                    Catch::Contains("boom"));
  CHECK(!st.done());
  bool waited = false;
  build_stage(
      st, "config", [](const fs::path& dir) { write_number(dir, 7); }, [&](const std::string&) { waited = true; });
  CHECK(!waited);
  CHECK(read_number(st) == 7);
  // The failed build's partial folder was removed by the next builder.
  for (const auto& e : fs::directory_iterator(tmp.path())) CHECK(e.path() == st.dir);
}
