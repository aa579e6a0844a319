// Marked numbers in Markdown recomputed from CSV files (analysis/prose.h).

#include "analysis/prose.h"

#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace waggle::analysis {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

class Prose : public ::testing::Test {
 protected:
  void SetUp() override {
    // ctest runs each test as its own process, in parallel: one folder each.
    dir_ = fs::temp_directory_path() / ("waggle_prose_test_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "sub");
    std::ofstream(dir_ / "sub" / "summary.csv")
        << "point,base,B_mean,B_ci_high,I_mean\n"
           "p000,../set1.ini,76.1,89.30108641530549,142682.1\n"
           "p001,../set1.ini,166.8,200.5,62317.26\n"
           "p002,../rcs.ini,\"516\",540.2,-0.001\n";
  }
  void TearDown() override { fs::remove_all(dir_); }
  ProseResult render(const std::string& text) { return render_prose(text, dir_ / "findings.md"); }
  std::string error_of(const std::string& text) {
    try {
      render(text);
    } catch (const ProseError& e) {
      return e.what();
    }
    return "";
  }
  fs::path dir_;
};

TEST_F(Prose, RecomputesEachMarkedValueAndKeepsTheRest) {
  const std::string text =
      "# Loss\n\nBlocks rise from <!--= pm(sub/summary.csv[point=p000].B) ; .1 -->70 ± 1<!--/--> to\n"
      "<!--= sub/summary.csv[point=p001].B_mean -->166.8<!--/--> (I <!--= sub/summary.csv[point=p000].I_mean ; ,.0 "
      "-->?<!--/-->).\n";
  const ProseResult r = render(text);
  ASSERT_EQ(r.values.size(), 3u);
  EXPECT_EQ(r.values[0].line, 3);
  EXPECT_EQ(r.values[0].found, "70 ± 1");
  EXPECT_EQ(r.values[0].expected, "76.1 ± 13.2");
  EXPECT_EQ(r.values[1].found, r.values[1].expected) << "an agreeing value";
  EXPECT_EQ(r.values[2].line, 4);
  EXPECT_EQ(r.values[2].expected, "142,682");
  EXPECT_EQ(r.text,
            "# Loss\n\nBlocks rise from <!--= pm(sub/summary.csv[point=p000].B) ; .1 -->76.1 ± 13.2<!--/--> to\n"
            "<!--= sub/summary.csv[point=p001].B_mean -->166.8<!--/--> (I <!--= sub/summary.csv[point=p000].I_mean ; "
            ",.0 -->142,682<!--/-->).\n");
  EXPECT_EQ(render(r.text).text, r.text) << "rendering is idempotent";
}

TEST_F(Prose, MarkersInCodeAreExamples) {
  const std::string text =
      "A marker: `<!--= no.csv[a=b].c ; .1 -->1<!--/-->` and ``<!--= x -->``.\n"
      "```\n<!--= no.csv[a=b].c -->1<!--/-->\n```\n"
      "Real: <!--= sub/summary.csv[point=p000].B_mean -->0<!--/-->.\n";
  const ProseResult r = render(text);
  ASSERT_EQ(r.values.size(), 1u);
  EXPECT_EQ(r.values[0].line, 5);
  EXPECT_EQ(r.values[0].expected, "76.1");
  EXPECT_EQ(r.text, text.substr(0, text.size() - 11) + "76.1<!--/-->.\n");
}

TEST_F(Prose, ArithmeticAggregatesAndFormats) {
  auto value = [&](const std::string& marker) {
    return render("<!--=" + marker + "-->x<!--/-->").values.at(0).expected;
  };
  EXPECT_EQ(value("sub/summary.csv[point=p001].B_mean / sub/summary.csv[point=p000].B_mean ; .2"), "2.19");
  EXPECT_EQ(value("(1 + 2) * -3 ; .0"), "-9");
  EXPECT_EQ(value("min(sub/summary.csv[base=../set1.ini].B_mean)"), "76.1");
  EXPECT_EQ(value("max(sub/summary.csv[].B_mean) ; .0"), "516") << "a quoted CSV field";
  EXPECT_EQ(value("count(sub/summary.csv[base=../set1.ini].I_mean)"), "2");
  EXPECT_EQ(value("count(sub/summary.csv[base=../set*].I_mean)"), "2") << "a prefix";
  EXPECT_EQ(value("count(sub/summary.csv[point=p00*].I_mean)"), "3");
  EXPECT_EQ(value("mean(sub/summary.csv[base=../set1.ini].B_mean) ; .2"), "121.45");
  EXPECT_EQ(value("sub/summary.csv[base!=../set1.ini].B_mean ; .0"), "516") << "a negation";
  EXPECT_EQ(value("max(sub/summary.csv[base=../set*,point!=p001].B_mean)"), "76.1");
  EXPECT_EQ(value("sub/summary.csv[point=p001].I_mean ; ,.1"), "62,317.3");
  EXPECT_EQ(value("sub/summary.csv[point=p002].I_mean ; .1"), "0.0") << "no negative zero";
  EXPECT_EQ(value("0.125 ; %.1"), "12.5%");
  EXPECT_EQ(value("1234567 ; ,.0"), "1,234,567");
  EXPECT_EQ(value("-1234 ; ,.0"), "-1,234");
}

TEST_F(Prose, ErrorsNameTheFileLineAndFault) {
  const std::string file = (dir_ / "findings.md").string() + ":2: ";
  EXPECT_THAT(error_of("\n<!--= sub/summary.csv[point=p009].B_mean -->1<!--/-->"),
              HasSubstr(file + "no row of sub/summary.csv matches [point=p009]"));
  EXPECT_THAT(error_of("\n<!--= count(sub/summary.csv[point!=p00*].B_mean) -->1<!--/-->"),
              HasSubstr(file + "no row of sub/summary.csv matches [point!=p00*]"));
  EXPECT_THAT(error_of("\n<!--= sub/summary.csv[base=../set1.ini].B_mean -->1<!--/-->"),
              HasSubstr(file + "2 rows of sub/summary.csv match"));
  EXPECT_THAT(error_of("\n<!--= sub/summary.csv[point=p000].Q -->1<!--/-->"), HasSubstr("has no column 'Q'"));
  EXPECT_THAT(error_of("\n<!--= sub/summary.csv[nope=1].B_mean -->1<!--/-->"), HasSubstr("has no column 'nope'"));
  EXPECT_THAT(error_of("\n<!--= missing.csv[point=p000].B -->1<!--/-->"), HasSubstr(file));
  EXPECT_THAT(error_of("\n<!--= sub/summary.csv[point=p000].B_mean -->1"), HasSubstr(file + "a marked value without"));
  EXPECT_THAT(error_of("\n<!--= 1 + -->1<!--/-->"), HasSubstr(file + "the expression ends early"));
  EXPECT_THAT(error_of("\n<!--= 1 ; .x -->1<!--/-->"), HasSubstr("is not .N, ,.N or %.N"));
  EXPECT_THAT(error_of("\n<!--= median(sub/summary.csv[].B_mean) -->1<!--/-->"),
              HasSubstr("unknown function 'median'"));
  EXPECT_THAT(error_of("\n| <!--= 1 | .1 -->1<!--/--> |"), HasSubstr("unexpected '| .1'"))
      << "'|' is not the separator";
  EXPECT_THAT(error_of("\n<!--= 2 * pm(sub/summary.csv[point=p000].B) -->1<!--/-->"),
              HasSubstr("pm() must be the whole expression"));
  EXPECT_THAT(error_of("\n<!--= 1 2 -->1<!--/-->"), HasSubstr("unexpected '2'"));
}

}  // namespace
}  // namespace waggle::analysis
