// libFuzzer target over the trial-record reader (experiments/record_io.h) that report,
// merge and `run --resume` use: a record file's bytes in, std::invalid_argument or a
// record out. A record it accepts must survive a round trip: writing it and reading it
// back gives the same text again, and the tables and the report that `report` writes from
// it are made without an exception (tests/fuzz/README.md).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

#include "experiments/record_io.h"
#include "experiments/report.h"
#include "experiments/results.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace ctcr::experiments;
  const std::string text(reinterpret_cast<const char*>(data), size);
  StoredRecord first;
  try {
    first = RecordFromJson(text, "fuzz.json");
  } catch (const std::invalid_argument&) {
    return 0;  // refused, naming the source
  }
  // Accepted: what it writes must read back, and write the same again.
  const std::string once = RecordToJson(first.record, first.config_json, first.wall_s);
  StoredRecord second;
  try {
    second = RecordFromJson(once, "fuzz-roundtrip.json");
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "a record it accepted does not read back once written: %s\n", e.what());
    std::abort();
  }
  const std::string twice = RecordToJson(second.record, second.config_json, second.wall_s);
  if (twice != once) {
    std::fprintf(stderr, "round trip changed the record:\n--- once\n%s\n--- twice\n%s\n",
                 once.c_str(), twice.c_str());
    std::abort();
  }
  // What `report` (and every run, after each trial) makes of the records it read: each
  // table and the report. Any exception here is a bug: the record was accepted.
  const std::vector<StoredRecord> records = {first, second};
  (void)TrialsCsv(records);
  (void)CollisionsCsv(records);
  (void)TimelineCsv(first.record);
  (void)SummaryJson(records);
  (void)FormatReport(records);
  (void)FormatTable2(records);
  return 0;
}
