// Output helpers: JSON strings, atomic writes, and output folders that
// `--force` may replace.

#include "core/number.h"
#include "experiment/output.h"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include <cmath>
#include <cstdint>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace waggle::experiment {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// Strict UTF-8 (RFC 3629): no overlong forms, no surrogates, nothing above U+10FFFF.
bool valid_utf8(std::string_view s) {
  for (std::size_t i = 0; i < s.size();) {
    const auto c = static_cast<unsigned char>(s[i]);
    std::size_t len = c < 0x80 ? 1 : (c >> 5) == 6 ? 2 : (c >> 4) == 14 ? 3 : (c >> 3) == 30 ? 4 : 0;
    if (len == 0 || i + len > s.size()) return false;
    std::uint32_t cp = len == 1 ? c : len == 2 ? (c & 0x1f) : len == 3 ? (c & 0x0f) : (c & 0x07);
    for (std::size_t k = 1; k < len; ++k) {
      const auto b = static_cast<unsigned char>(s[i + k]);
      if ((b & 0xc0) != 0x80) return false;
      cp = (cp << 6) | (b & 0x3f);
    }
    const std::uint32_t min[] = {0, 0, 0x80, 0x800, 0x10000};
    if (cp < min[len] || (cp >= 0xd800 && cp <= 0xdfff) || cp > 0x10ffff) return false;
    i += len;
  }
  return true;
}

// A JSON string literal: quotes, valid UTF-8, no raw control characters,
// only JSON's escapes.
bool valid_json_string(const std::string& j) {
  if (j.size() < 2 || j.front() != '"' || j.back() != '"' || !valid_utf8(j)) return false;
  for (std::size_t i = 1; i + 1 < j.size(); ++i) {
    const auto c = static_cast<unsigned char>(j[i]);
    if (c < 0x20) return false;
    if (c == '"') return false;
    if (c != '\\') continue;
    const char e = j[++i];
    if (e == 'u') {
      if (i + 4 >= j.size()) return false;
      for (int k = 1; k <= 4; ++k) {
        if (!std::isxdigit(static_cast<unsigned char>(j[i + k]))) return false;
      }
      i += 4;
    } else if (std::string_view("\"\\/bfnrt").find(e) == std::string_view::npos) {
      return false;
    }
  }
  return true;
}

TEST(Csv, ParseReadsBackWhatQuoteWrites) {
  const std::vector<std::vector<std::string>> rows = {
      {"plain", "with, comma", "with \"quotes\""},
      {"two\nlines", "cr\rhere", ""},
      {"", "x", "last"},
  };
  std::string text;
  for (const auto& row : rows) {
    for (std::size_t k = 0; k < row.size(); ++k) {
      if (k > 0) text += ',';
      text += csv_quote(row[k]);
    }
    text += "\r\n";
  }
  EXPECT_EQ(csv_parse(text), rows);
  EXPECT_EQ(csv_parse(text + "\n\n"), rows) << "empty lines are skipped";
  text.resize(text.size() - 2);
  EXPECT_EQ(csv_parse(text), rows) << "no line break after the last row";
  EXPECT_EQ(csv_parse("\"\"\n"), (std::vector<std::vector<std::string>>{{""}}));
  EXPECT_EQ(csv_parse("a,\n"), (std::vector<std::vector<std::string>>{{"a", ""}}));
}

TEST(NumberFields, ReadBackWhatCsvNumberWritesAndRefuseTheRest) {
  for (double v : {0.0, 1.0, -2.5, 0.1, 1e-300, 12345678.9, 3.0e15}) {
    EXPECT_EQ(parse_double_field(core::format_number(v), "f"), v) << core::format_number(v);
  }
  EXPECT_TRUE(std::isnan(parse_double_field("nan", "f")));
  EXPECT_EQ(parse_double_field("inf", "f"), HUGE_VAL);
  EXPECT_EQ(parse_double_field("-inf", "f"), -HUGE_VAL);
  EXPECT_EQ(parse_int_field("-42", "f"), -42);
  EXPECT_EQ(parse_uint_field("18446744073709551615", "f"), UINT64_MAX);
  for (const char* bad : {"", " 1", "1 ", "12x", "1,5", "0x10", "+1", "one"}) {
    EXPECT_THROW(parse_double_field(bad, "f"), OutputError) << "'" << bad << "'";
    EXPECT_THROW(parse_int_field(bad, "f"), OutputError) << "'" << bad << "'";
  }
  EXPECT_THROW(parse_int_field("1.5", "f"), OutputError);
  EXPECT_THROW(parse_uint_field("-1", "f"), OutputError);
  EXPECT_THROW(parse_uint_field("18446744073709551616", "f"), OutputError);
  EXPECT_THROW(parse_double_field("1e999", "f"), OutputError);
  try {
    parse_int_field("7;", "runs.csv line 3");
    FAIL();
  } catch (const OutputError& e) {
    EXPECT_STREQ(e.what(), "runs.csv line 3: '7;' is not an integer");
  }
}

TEST(JsonString, KeepsValidUtf8AndEscapes) {
  EXPECT_EQ(json_string("caf\xc3\xa9 \xe2\x82\xac \xf0\x9f\x90\x9d"), "\"caf\xc3\xa9 \xe2\x82\xac \xf0\x9f\x90\x9d\"");
  EXPECT_EQ(json_string("a\"b\\c\nd\x01"), "\"a\\\"b\\\\c\\nd\\u0001\"");
}

TEST(JsonString, ReplacesInvalidUtf8) {
  EXPECT_EQ(json_string("\xff"), "\"\xef\xbf\xbd\"");
  EXPECT_EQ(json_string("a\x80z"), "\"a\xef\xbf\xbdz\"") << "a stray continuation byte";
  EXPECT_EQ(json_string("\xc0\xaf"), "\"\xef\xbf\xbd\xef\xbf\xbd\"") << "overlong '/'";
  EXPECT_EQ(json_string("\xe0\x80\xaf"), "\"\xef\xbf\xbd\xef\xbf\xbd\xef\xbf\xbd\"") << "overlong 3-byte form";
  EXPECT_EQ(json_string("\xf0\x80\x80\xaf"), "\"\xef\xbf\xbd\xef\xbf\xbd\xef\xbf\xbd\xef\xbf\xbd\"")
      << "overlong 4-byte form";
  EXPECT_EQ(json_string("\xed\xa0\x80"), "\"\xef\xbf\xbd\xef\xbf\xbd\xef\xbf\xbd\"") << "a surrogate, U+D800";
  EXPECT_EQ(json_string("\xf4\x90\x80\x80"), "\"\xef\xbf\xbd\xef\xbf\xbd\xef\xbf\xbd\xef\xbf\xbd\"")
      << "above U+10FFFF";
  EXPECT_EQ(json_string("x\xe2\x82"), "\"x\xef\xbf\xbd\"") << "a truncated sequence is one replacement";
  EXPECT_EQ(json_string("\xe2\x82y"), "\"\xef\xbf\xbdy\"");
  EXPECT_EQ(json_string("\xed\x9f\xbf"), "\"\xed\x9f\xbf\"") << "U+D7FF, just below the surrogates";
  EXPECT_EQ(json_string("\xf4\x8f\xbf\xbf"), "\"\xf4\x8f\xbf\xbf\"") << "U+10FFFF";
}

TEST(JsonString, AnyBytesGiveAValidJsonString) {
  std::mt19937 rng(7);
  for (int n = 0; n < 20000; ++n) {
    std::string s(1 + rng() % 8, '\0');
    for (char& c : s) c = static_cast<char>(rng() % 2 ? 0x80 + rng() % 0x80 : rng() % 0x100);
    const std::string j = json_string(s);
    ASSERT_TRUE(valid_json_string(j)) << "input bytes gave " << j;
  }
}

class OutputFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("waggle_output_test_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  static std::string slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
  static void put(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }
  // Entries of dir_ (names), to see what an OutputDir left beside its folder.
  std::vector<std::string> entries() const {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(dir_)) out.push_back(e.path().filename().string());
    std::sort(out.begin(), out.end());
    return out;
  }
  fs::path dir_;
};

// Another process (on another host sharing the folder, or with the same pid
// in another container) writing the same file must not collide with us.
TEST_F(OutputFiles, WriteFileAtomicSurvivesAnotherWritersTempName) {
  const fs::path target = dir_ / "summary.json";
  fs::create_directories(target.string() + ".tmp." + std::to_string(::getpid()));
  write_file_atomic(target, "whole\n");
  EXPECT_EQ(slurp(target), "whole\n");
  for (const auto& e : fs::directory_iterator(dir_)) {
    const std::string n = e.path().filename().string();
    EXPECT_TRUE(n == "summary.json" || n == "summary.json.tmp." + std::to_string(::getpid())) << n;
  }
}

TEST_F(OutputFiles, WriteFileAtomicReplacesWholeAndKeepsUsualPermissions) {
  const fs::path target = dir_ / "sub" / "a.csv";
  write_file_atomic(target, "old");
  write_file_atomic(target, "new");
  EXPECT_EQ(slurp(target), "new");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_ / "sub"), fs::directory_iterator()), 1);
  const mode_t mask = ::umask(022);
  ::umask(mask);
  EXPECT_EQ(static_cast<mode_t>(fs::status(target).permissions()) & 0777, 0666 & ~mask);
  EXPECT_NE(unique_name_part(), unique_name_part());
}

TEST_F(OutputFiles, OutputDirCreatesAMarkedFolder) {
  const fs::path out = dir_ / "out";
  OutputDir od = OutputDir::open(out, false, {}, "waggle test");
  EXPECT_FALSE(od.staging());
  EXPECT_EQ(od.path(), out);
  EXPECT_TRUE(has_output_marker(out));
  EXPECT_THAT(slurp(out / kOutputMarker), HasSubstr("waggle test"));
  od.commit();
  EXPECT_TRUE(fs::is_directory(out));
}

TEST_F(OutputFiles, OutputDirWithoutForceRefusesFolderWithFiles) {
  const fs::path out = dir_ / "out";
  fs::create_directories(out);
  put(out / "precious.txt", "keep");
  try {
    OutputDir::open(out, false, {});
    FAIL() << "an existing folder with files was accepted";
  } catch (const OutputError& e) {
    EXPECT_THAT(e.what(), HasSubstr(out.string()));
    EXPECT_THAT(e.what(), HasSubstr("--force"));
  }
  EXPECT_EQ(slurp(out / "precious.txt"), "keep");
}

TEST_F(OutputFiles, OutputDirForceRefusesFolderWithoutMarker) {
  const fs::path out = dir_ / "out";
  fs::create_directories(out);
  put(out / "precious.txt", "keep");
  try {
    OutputDir::open(out, true, {});
    FAIL() << "--force accepted a folder waggle did not make";
  } catch (const OutputError& e) {
    EXPECT_THAT(e.what(), HasSubstr(out.string()));
    EXPECT_THAT(e.what(), HasSubstr(kOutputMarker));
  }
  EXPECT_EQ(slurp(out / "precious.txt"), "keep");
  EXPECT_EQ(entries(), std::vector<std::string>{"out"}) << "no staging folder may be left";
}

TEST_F(OutputFiles, OutputDirForceRefusesFolderHoldingOtherResults) {
  const fs::path out = dir_ / "paper";
  OutputDir::open(out, false, {}).commit();
  put(out / "runs.csv", "old");
  OutputDir::open(out / "readings" / "spec", false, {}).commit();  // another command's output inside
  put(out / "readings" / "spec" / "runs.csv", "spec");
  try {
    OutputDir::open(out, true, {});
    FAIL() << "--force accepted a folder holding another command's results";
  } catch (const OutputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("holds other results"));
    EXPECT_THAT(e.what(), HasSubstr((out / "readings" / "spec").string()));
  }
  EXPECT_EQ(slurp(out / "readings" / "spec" / "runs.csv"), "spec");
  EXPECT_EQ(entries(), std::vector<std::string>{"paper"}) << "no staging folder may be left";
  // Without the inner results, the same folder is replaceable.
  fs::remove_all(out / "readings");
  OutputDir::open(out, true, {}).commit();
  EXPECT_FALSE(fs::exists(out / "runs.csv"));
}

TEST_F(OutputFiles, OutputDirForceRefusesFolderHoldingInput) {
  const fs::path out = dir_ / "out";
  OutputDir::open(out, false, {}).commit();
  fs::create_directories(out / "deep");
  put(out / "deep" / "base.ini", "[robots]\ncount = 3\n");
  put(out / "runs.csv", "old");
  // Named by a path that only weakly_canonical reduces to the same file.
  const std::string input = (dir_ / "x" / ".." / "out" / "deep" / "base.ini").string();
  try {
    OutputDir::open(out, true, {"elsewhere.ini", input});
    FAIL() << "--force accepted a folder holding an input";
  } catch (const OutputError& e) {
    EXPECT_THAT(e.what(), HasSubstr(out.string()));
    EXPECT_THAT(e.what(), HasSubstr("base.ini"));
  }
  EXPECT_EQ(slurp(out / "runs.csv"), "old");
  EXPECT_TRUE(fs::exists(out / "deep" / "base.ini"));
}

TEST_F(OutputFiles, OutputDirForceRefusesCurrentFolder) {
  OutputDir::open(dir_ / "out", false, {}).commit();
  put(dir_ / "out" / "runs.csv", "old");
  const fs::path here = fs::current_path();
  fs::current_path(dir_ / "out");
  std::string what;
  try {
    OutputDir::open(".", true, {});
  } catch (const OutputError& e) {
    what = e.what();
  }
  try {
    OutputDir::open("..", true, {});  // holds the current folder
    what += " | accepted ..";
  } catch (const OutputError& e) {
    what += std::string(" | ") + e.what();
  }
  fs::current_path(here);
  EXPECT_THAT(what, HasSubstr("current folder"));
  EXPECT_THAT(what, ::testing::Not(HasSubstr("accepted")));
  EXPECT_EQ(slurp(dir_ / "out" / "runs.csv"), "old");
}

TEST_F(OutputFiles, OutputDirWithoutCommitKeepsOldResults) {
  const fs::path out = dir_ / "out";
  OutputDir::open(out, false, {}).commit();
  put(out / "runs.csv", "old");
  {
    OutputDir od = OutputDir::open(out, true, {});
    ASSERT_TRUE(od.staging());
    EXPECT_NE(od.path(), out);
    EXPECT_EQ(fs::canonical(od.path().parent_path()), fs::canonical(dir_)) << "staged beside the old folder";
    EXPECT_TRUE(has_output_marker(od.path()));
    put(od.path() / "runs.csv", "half");
    EXPECT_EQ(slurp(out / "runs.csv"), "old") << "the old results stay while the new run writes";
    // The run fails: no commit.
  }
  EXPECT_EQ(slurp(out / "runs.csv"), "old");
  EXPECT_EQ(entries(), std::vector<std::string>{"out"}) << "the staging folder is removed";
}

TEST_F(OutputFiles, OutputDirCommitSwapsInTheNewFolder) {
  const fs::path out = dir_ / "out";
  OutputDir::open(out, false, {}, "first").commit();
  put(out / "runs.csv", "old");
  put(out / "stale.csv", "from the old run");
  OutputDir od = OutputDir::open(out, true, {}, "second");
  put(od.path() / "runs.csv", "new");
  od.commit();
  EXPECT_EQ(slurp(out / "runs.csv"), "new");
  EXPECT_FALSE(fs::exists(out / "stale.csv")) << "the folder is replaced whole";
  EXPECT_THAT(slurp(out / kOutputMarker), HasSubstr("second"));
  EXPECT_EQ(entries(), std::vector<std::string>{"out"}) << "neither the old nor the staging folder is left";
}

TEST_F(OutputFiles, ClearOutputDirKeepsOnlyTheMarker) {
  const fs::path out = dir_ / "out";
  OutputDir::open(out, false, {}).commit();
  fs::create_directories(out / "runs" / "p000_r000");
  put(out / "manifest.csv", "x");
  clear_output_dir(out);
  EXPECT_EQ(std::distance(fs::directory_iterator(out), fs::directory_iterator()), 1);
  EXPECT_TRUE(has_output_marker(out));
}

}  // namespace
}  // namespace waggle::experiment
