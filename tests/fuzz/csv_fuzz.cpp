// Fuzz target: the CSV reader behind the study's stage files (learning curves), then a column
// lookup as the study does.
#include "fuzz_support.hpp"

#include <armxfer/io/csv.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  armxfer::fuzz::expect_refusal_or_success([&] {
    const armxfer::CsvTable t = armxfer::parse_csv(armxfer::fuzz::text(data, size));
    static_cast<void>(t.column_index("timesteps"));
  });
  return 0;
}
