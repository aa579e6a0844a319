#pragma once
// Shared by the file-based fuzz targets (scenario and sweep readers): a
// per-process scratch folder holding copies of the repository's scenario files,
// so inputs may name real base files, and helpers to split an input into file
// text and --set overrides.
//
// Layout: <scratch>/scenarios/*.ini and <scratch>/scenarios/studies/*.ini (the
// same copies), with the input written to <scratch>/scenarios/studies/fuzz.ini.
// So `base = base.ini`, `base = ../set1.ini` and
// `base = ../../scenarios/base.ini` (the forms the repository's files use) all
// resolve. The folder lives under /dev/shm when it is writable, else $TMPDIR,
// and is removed at exit.

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

namespace waggle::fuzz {

namespace fs = std::filesystem;

class Scratch {
 public:
  static Scratch& get() {
    static Scratch s;
    return s;
  }
  const fs::path& studies() const { return studies_; }
  // Writes `text` to studies()/name and returns its path.
  std::string write(const std::string& name, std::string_view text) const {
    const fs::path p = studies_ / name;
    std::ofstream out(p, std::ios::binary | std::ios::trunc);
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    out.close();
    if (!out) {
      std::fprintf(stderr, "fuzz: cannot write %s\n", p.c_str());
      std::abort();
    }
    return p.string();
  }

 private:
  Scratch() {
    std::string parent = "/dev/shm";
    if (::access(parent.c_str(), W_OK) != 0) {
      const char* t = std::getenv("TMPDIR");
      parent = t != nullptr && *t != '\0' ? t : "/tmp";
    }
    std::string templ = parent + "/waggle_fuzz_XXXXXX";
    if (::mkdtemp(templ.data()) == nullptr) {
      std::perror("fuzz: mkdtemp");
      std::abort();
    }
    root_ = templ;
    studies_ = root_ / "scenarios" / "studies";
    fs::create_directories(studies_);
    const fs::path src = fs::path(WAGGLE_SOURCE_DIR) / "scenarios";
    for (const auto& e : fs::directory_iterator(src)) {
      if (e.path().extension() != ".ini") continue;
      fs::copy_file(e.path(), root_ / "scenarios" / e.path().filename());
      fs::copy_file(e.path(), studies_ / e.path().filename());
    }
    std::atexit([] {
      std::error_code ec;
      fs::remove_all(Scratch::get().root_, ec);
    });
  }
  fs::path root_;
  fs::path studies_;
};

// An input is the file's text, optionally followed by a NUL byte and
// newline-separated "key=value" overrides (empty lines skipped).
struct Input {
  std::string_view file;
  std::vector<std::string> overrides;
};

inline Input split_input(const std::uint8_t* data, std::size_t size) {
  const std::string_view all(reinterpret_cast<const char*>(data), size);
  Input in;
  const auto nul = all.find('\0');
  in.file = all.substr(0, nul);
  if (nul == std::string_view::npos) return in;
  std::string_view rest = all.substr(nul + 1);
  while (!rest.empty()) {
    const auto nl = rest.find('\n');
    const std::string_view line = rest.substr(0, nl);
    if (!line.empty()) in.overrides.emplace_back(line);
    if (nl == std::string_view::npos) break;
    rest.remove_prefix(nl + 1);
  }
  return in;
}

[[noreturn]] inline void fail(const char* what, const std::string& detail) {
  std::fprintf(stderr, "invariant violated: %s\n%s\n", what, detail.c_str());
  std::abort();
}

}  // namespace waggle::fuzz
