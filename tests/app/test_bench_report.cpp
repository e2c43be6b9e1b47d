#include "bench_report.hpp"
#include "cli_parse.hpp"

#include <gtest/gtest.h>

namespace topex {
namespace {

// Three planners on one world, three seeds each, numbers picked so the medians are easy to
// check by hand.
const char* kCsv =
    "world,planner,seed,sim_time_s,explored_volume_m3,detected_volume_m3,reachable_volume_m3,"
    "coverage,efficiency_m3s,time_to_50_s,time_to_90_s,distance_m,avg_speed_ms,max_speed_ms,"
    "collisions,completed,stop_reason,planner_ms_p50,planner_ms_p99,planner_ms_max\n"
    "w,topo,1,900,900,950,1000,0.90,6,100,300,600,0.66,0.75,0,true,complete,2,30,50\n"
    "w,topo,2,900,950,980,1000,0.95,9,90,200,630,0.70,0.75,0,true,complete,3,40,60\n"
    "w,topo,3,900,990,995,1000,0.99,3,120,,500,0.60,0.75,1,false,time limit,4,20,40\n"
    "w,gbplanner,1,900,800,900,1000,0.80,2,200,,400,0.45,0.75,0,false,time limit,10,100,200\n"
    "w,gbplanner,2,900,910,950,1000,0.91,4,150,600,420,0.48,0.75,0,false,time limit,12,90,150\n"
    "w,gbplanner,3,900,920,960,1000,0.92,5,160,500,450,0.50,0.75,0,false,time limit,11,95,180\n"
    "w,oracle,1,900,990,995,1000,0.99,12,50,100,300,0.74,0.75,0,true,complete,1,2,3\n"
    "w,oracle,2,900,990,995,1000,0.99,10,60,150,320,0.73,0.75,0,true,complete,1,2,3\n"
    "w,oracle,3,900,990,995,1000,0.99,8,55,120,310,0.72,0.75,0,true,complete,1,2,3\n";

// The same runs with the active-exploration efficiency column: topo {5, 12, 7} → 7,
// gbplanner {3.5, 5, 4} → 4 (1.75×), the oracle {14, 11, 9} → 11 (2.75×).
std::string withActiveColumn() {
  const double active[] = {5, 12, 7, 3.5, 5, 4, 14, 11, 9};
  std::string out;
  size_t start = 0;
  for (int line = 0; start < std::string(kCsv).size(); ++line) {
    const std::string csv(kCsv);
    const size_t end = csv.find('\n', start);
    out += csv.substr(start, end - start);
    out += ',';
    out += line == 0 ? std::string("efficiency_active_m3s") : std::to_string(active[line - 1]);
    out += '\n';
    start = end + 1;
  }
  return out;
}

std::string rowOf(const std::string& report, const std::string& planner) {
  const size_t at = report.find("| " + planner + " |");
  EXPECT_NE(at, std::string::npos) << planner;
  return report.substr(at, report.find('\n', at) - at);
}

TEST(BenchReport, CsvRoundTrips) {
  const std::vector<RunRow> rows = parseResultsCsv(kCsv);
  ASSERT_EQ(rows.size(), 9u);
  EXPECT_EQ(rows[2].stop_reason, "time limit");
  EXPECT_FALSE(rows[2].time_to_90_s.has_value());
  EXPECT_EQ(rows[2].collisions, 1);
  // Written and read back, nothing changes (numbers are written without trailing zeros).
  const std::string written = resultsCsv(rows);
  EXPECT_EQ(resultsCsv(parseResultsCsv(written)), written);
  EXPECT_NE(written.find("w,topo,3,900,990,995,1000,0.99,3,120,,500,0.6,0.75,1,false,time limit"),
            std::string::npos);
}

TEST(BenchReport, MediansAndRatiosMatchTheHandComputedValues) {
  const std::string report = benchReport(parseResultsCsv(kCsv), 0.75);
  // topo: efficiency median of {6, 9, 3} = 6; gbplanner's median of {2, 4, 5} = 4 → 1.50×.
  // time to 90 %: topo {300, 200} → 250 s; oracle {100, 150, 120} → 120 s → 2.08×.
  // coverage median 95 %, distance 600, speed median 0.66/0.75 = 0.88, collisions total 1,
  // step p50 median 3, p99 median 30.
  EXPECT_EQ(rowOf(report, "topo"),
            "| topo | 3 | 6.00 | 1.50 | — | — | 250 s | 2.08 | 2/3 | 95.0 % | 600 | 0.88 | 1 | 3.0 | 30.0 |");
  // gbplanner: efficiency 4 → 1.00×; time to 90 % {600, 500} → 550 s → 4.58× the oracle.
  EXPECT_EQ(rowOf(report, "gbplanner"),
            "| gbplanner | 3 | 4.00 | 1.00 | — | — | 550 s | 4.58 | 2/3 | 91.0 % | 420 | 0.64 | 0 | 11.0 | 95.0 |");
  EXPECT_EQ(rowOf(report, "oracle"),
            "| oracle | 3 | 10.00 | 2.50 | — | — | 120 s | 1.00 | 3/3 | 99.0 % | 310 | 0.97 | 0 | 1.0 | 2.0 |");
}

TEST(BenchReport, ActiveEfficiencyColumnIsReadWrittenAndReported) {
  const std::vector<RunRow> rows = parseResultsCsv(withActiveColumn());
  ASSERT_EQ(rows.size(), 9u);
  ASSERT_TRUE(rows[3].efficiency_active_m3s.has_value());
  EXPECT_DOUBLE_EQ(*rows[3].efficiency_active_m3s, 3.5);
  const std::string written = resultsCsv(rows);
  EXPECT_EQ(resultsCsv(parseResultsCsv(written)), written);
  EXPECT_NE(written.find(",4,20,40,7\n"), std::string::npos) << written;
  // An old file is read without the column and written with an empty one.
  EXPECT_NE(resultsCsv(parseResultsCsv(kCsv)).find(",4,20,40,\n"), std::string::npos);

  const std::string report = benchReport(rows, 0.75);
  EXPECT_EQ(rowOf(report, "topo"),
            "| topo | 3 | 6.00 | 1.50 | 7.00 | 1.75 | 250 s | 2.08 | 2/3 | 95.0 % | 600 | 0.88 | 1 | "
            "3.0 | 30.0 |");
  const std::string oracle = rowOf(report, "oracle");
  EXPECT_TRUE(oracle.starts_with("| oracle | 3 | 10.00 | 2.50 | 11.00 | 2.75 | 120 s")) << oracle;
  // Merged with an old file for another planner's seeds, a median over some seeds only is not
  // shown: topo's three runs lose theirs when one more topo run has no value.
  std::vector<RunRow> merged = rows;
  RunRow old = parseResultsCsv(kCsv)[0];
  old.seed = 4;
  merged.push_back(old);
  const std::string topo = rowOf(benchReport(merged, 0.75), "topo");
  EXPECT_TRUE(topo.starts_with("| topo | 4 | 6.00 | 1.50 | — | — | 300 s")) << topo;
}

TEST(BenchReport, MissingBaselinesLeaveRatiosEmpty) {
  std::vector<RunRow> rows = parseResultsCsv(kCsv);
  std::erase_if(rows, [](const RunRow& r) { return r.planner != "topo"; });
  const std::string line = rowOf(benchReport(rows, 0.75), "topo");
  EXPECT_EQ(line, "| topo | 3 | 6.00 | — | — | — | 250 s | — | 2/3 | 95.0 % | 600 | 0.88 | 1 | 3.0 | 30.0 |");
}

TEST(BenchReport, MalformedCsvNamesTheLine) {
  try {
    parseResultsCsv(std::string(kCsv) + "w,topo,4,notanumber\n");
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("line 11"), std::string::npos) << e.what();
  }
}

TEST(BenchReport, MedianOfEvenAndOddCounts) {
  EXPECT_EQ(*median({3, 1, 2}), 2.0);
  EXPECT_EQ(*median({4, 1, 3, 2}), 2.5);
  EXPECT_FALSE(median({}).has_value());
}

TEST(CliParse, ValuesAndTheirErrors) {
  EXPECT_EQ(*parseVector("1,-2.5,3"), Eigen::Vector3d(1, -2.5, 3));
  EXPECT_FALSE(parseVector("1,2"));
  EXPECT_FALSE(parseVector("1,2,x"));
  EXPECT_FALSE(parseVector("1,2,nan"));
  EXPECT_TRUE(parseBox("0,0,0,1,2,3"));
  EXPECT_FALSE(parseBox("0,0,0,1,0,3"));  // min == max on y
  EXPECT_EQ(*parseSeedRange("3-5"), (std::vector<uint64_t>{3, 4, 5}));
  EXPECT_EQ(*parseSeedRange("7"), (std::vector<uint64_t>{7}));
  EXPECT_FALSE(parseSeedRange("5-3"));
  EXPECT_FALSE(parseSeedRange("a-b"));
  EXPECT_EQ(*parseList("cave,mine"), (std::vector<std::string>{"cave", "mine"}));
  EXPECT_FALSE(parseList("cave,,mine"));
  EXPECT_FALSE(parseList("cave,"));
}

}  // namespace
}  // namespace topex
