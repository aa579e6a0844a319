#include "experiment/output.h"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>
#include <system_error>

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "core/number.h"
#include "waggle/version.h"

namespace waggle::experiment {

namespace fs = std::filesystem;

namespace {

std::string errno_text(int e) { return std::error_code(e, std::generic_category()).message(); }

// This host's name, reduced to [A-Za-z0-9_-] so that it fits in file names.
const std::string& host_part() {
  static const std::string host = [] {
    char buf[256] = {};
    std::string h = ::gethostname(buf, sizeof buf - 1) == 0 ? std::string(buf) : std::string();
    std::string out;
    for (char c : h) {
      if (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_') out += c;
    }
    return out.empty() ? std::string("host") : out.substr(0, 64);
  }();
  return host;
}

// Syncs a folder so that renames into it are on disk. Best effort: some file
// systems refuse fsync on folders, and the files themselves are synced.
void sync_dir(const fs::path& dir) {
  const int fd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  (void)::fsync(fd);
  ::close(fd);
}

// mkdir of a fresh, uniquely named folder `<parent>/<prefix><unique>`.
fs::path make_unique_dir(const fs::path& parent, const std::string& prefix) {
  for (int attempt = 0;; ++attempt) {
    const fs::path p = parent / (prefix + unique_name_part());
    if (::mkdir(p.c_str(), 0777) == 0) return p;
    if (errno != EEXIST || attempt >= 100) throw OutputError(errno_text(errno));
  }
}

fs::path canonical_or_absolute(const fs::path& p) {
  std::error_code ec;
  fs::path abs = fs::absolute(p, ec);
  if (ec) abs = p;
  fs::path c = fs::weakly_canonical(abs, ec);
  if (ec) c = abs.lexically_normal();
  if (c.filename().empty() && c.has_parent_path() && c != c.root_path()) c = c.parent_path();
  return c;
}

// True when `inner` is `outer` or lies inside it (both canonical).
bool same_or_inside(const fs::path& inner, const fs::path& outer) {
  auto i = inner.begin();
  for (auto o = outer.begin(); o != outer.end(); ++o, ++i) {
    if (o->empty()) continue;  // a trailing separator
    if (i == inner.end() || *i != *o) return false;
  }
  return true;
}

}  // namespace

std::string unique_name_part() {
  static std::atomic<std::uint64_t> counter{0};
  thread_local std::mt19937_64 rng([] {
    std::random_device rd;
    std::seed_seq seq{rd(), rd(), rd(), rd(), static_cast<unsigned>(::getpid()),
                      static_cast<unsigned>(std::chrono::steady_clock::now().time_since_epoch().count())};
    return std::mt19937_64(seq);
  }());
  char buf[40];
  std::snprintf(buf, sizeof buf, "%llx", static_cast<unsigned long long>(rng() ^ (counter++ * 0x9e3779b97f4a7c15ULL)));
  return host_part() + "." + std::to_string(::getpid()) + "." + buf;
}

std::optional<std::string> read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

void write_file_atomic(const fs::path& path, std::string_view content) {
  std::error_code ec;
  if (path.has_parent_path()) {
    fs::create_directories(path.parent_path(), ec);
    if (ec) throw OutputError("cannot create folder '" + path.parent_path().string() + "': " + ec.message());
  }
  fs::path tmp;
  int fd = -1;
  for (int attempt = 0; fd < 0; ++attempt) {
    tmp = path.string() + ".tmp." + unique_name_part();
    fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd < 0 && (errno != EEXIST || attempt >= 100)) {
      throw OutputError("cannot write '" + path.string() + "': cannot create a file in its folder: " +
                        errno_text(errno));
    }
  }
  const auto fail = [&](const std::string& what, int e) {
    ::close(fd);
    ::unlink(tmp.c_str());
    throw OutputError("cannot write '" + path.string() + "': " + what + ": " + errno_text(e));
  };
  for (std::size_t done = 0; done < content.size();) {
    const ssize_t n = ::write(fd, content.data() + done, content.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) fail("write failed", n < 0 ? errno : ENOSPC);
    done += static_cast<std::size_t>(n);
  }
  // On disk before the rename makes it visible: a crash never leaves a
  // complete-looking name (a run's summary.json) over missing data.
  if (::fsync(fd) != 0) fail("cannot flush it to disk", errno);
  if (::close(fd) != 0) {
    const int e = errno;
    ::unlink(tmp.c_str());
    throw OutputError("cannot write '" + path.string() + "': " + errno_text(e));
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int e = errno;
    ::unlink(tmp.c_str());
    throw OutputError("cannot write '" + path.string() + "': " + errno_text(e));
  }
  sync_dir(path.parent_path());
}

bool has_output_marker(const fs::path& dir) {
  std::error_code ec;
  return fs::is_regular_file(dir / kOutputMarker, ec);
}

void write_output_marker(const fs::path& dir, std::string_view made_by) {
  std::string line(made_by);
  line += " output (waggle ";
  line += kVersion;
  line += ", commit ";
  line += kGitCommit;
  line += "); `--force` may replace this folder\n";
  write_file_atomic(dir / kOutputMarker, line);
}

namespace {

constexpr std::string_view kOwns = "owns: ";

// The marker's first line and the names it lists.
std::pair<std::string, std::vector<std::string>> read_marker(const fs::path& dir) {
  std::pair<std::string, std::vector<std::string>> m;
  const std::optional<std::string> text = read_file(dir / kOutputMarker);
  if (!text) return m;
  std::istringstream in(*text);
  std::string line;
  bool first = true;
  while (std::getline(in, line)) {
    if (first) {
      m.first = line;
      first = false;
    } else if (line.rfind(kOwns, 0) == 0) {
      m.second.push_back(line.substr(kOwns.size()));
    }
  }
  return m;
}

void write_marker_names(const fs::path& dir, std::vector<std::string> names) {
  auto [first, listed] = read_marker(dir);
  if (first.empty()) throw OutputError("'" + dir.string() + "' has no " + kOutputMarker + " file");
  names.insert(names.end(), listed.begin(), listed.end());
  std::sort(names.begin(), names.end());
  names.erase(std::unique(names.begin(), names.end()), names.end());
  if (names == listed) return;
  std::string text = first + "\n";
  for (const std::string& n : names) {
    if (n.empty() || n == kOutputMarker || n.find('\n') != std::string::npos) continue;
    text += std::string(kOwns) + n + "\n";
  }
  write_file_atomic(dir / kOutputMarker, text);
}

}  // namespace

void add_output_names(const fs::path& dir, const std::vector<std::string>& names) { write_marker_names(dir, names); }

void record_output_names(const fs::path& dir) {
  std::vector<std::string> names;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec); !ec && it != fs::directory_iterator(); it.increment(ec)) {
    const std::string n = it->path().filename().string();
    // Temporary files of an atomic write in progress are nobody's to keep.
    if (n != kOutputMarker && n.find(".tmp.") == std::string::npos) names.push_back(n);
  }
  if (ec) throw OutputError("cannot read '" + dir.string() + "': " + ec.message());
  write_marker_names(dir, names);
}

void check_replaceable(const fs::path& dir, const std::vector<std::string>& inputs) {
  const std::string name = dir.string();
  const fs::path canon = canonical_or_absolute(dir);
  std::error_code ec;
  const fs::path cwd = canonical_or_absolute(fs::current_path(ec));
  if (!ec && same_or_inside(cwd, canon)) {
    throw OutputError(
        "--force refuses '" + name + "': it is " +
        (cwd == canon ? std::string("the current folder") : std::string("a folder holding the current folder")) +
        "; give --out a folder of its own");
  }
  for (const std::string& in : inputs) {
    if (same_or_inside(canonical_or_absolute(in), canon)) {
      throw OutputError("--force refuses '" + name + "': it holds '" + in +
                        "', an input of this command; give --out a folder of its own");
    }
  }
  if (!has_output_marker(dir)) {
    throw OutputError("--force refuses '" + name + "': waggle did not make it (it has no " + kOutputMarker +
                      " file); remove it yourself or give another --out");
  }
  // Results of another command put inside this folder (results/paper/spec
  // inside results/paper) are not this command's to delete.
  fs::recursive_directory_iterator it(dir, fs::directory_options::none, ec);
  for (; !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    if (it.depth() == 0 || it->path().filename() != kOutputMarker) continue;
    throw OutputError("--force refuses '" + name + "': it holds other results, '" + it->path().parent_path().string() +
                      "' (made by another waggle command); move them out or give another --out");
  }
  if (ec) throw OutputError("cannot read '" + name + "': " + ec.message());
  // What waggle did not write there is the user's: listed, never deleted.
  const auto owned = read_marker(dir).second;
  if (owned.empty()) return;  // a marker from before the lists: the folder is waggle's whole
  std::vector<std::string> foreign;
  for (fs::directory_iterator d(dir, ec); !ec && d != fs::directory_iterator(); d.increment(ec)) {
    const std::string n = d->path().filename().string();
    if (n == kOutputMarker || std::binary_search(owned.begin(), owned.end(), n)) continue;
    foreign.push_back(n + (d->is_directory() ? "/" : ""));
  }
  if (ec) throw OutputError("cannot read '" + name + "': " + ec.message());
  if (!foreign.empty()) {
    std::sort(foreign.begin(), foreign.end());
    std::string list;
    for (std::size_t k = 0; k < foreign.size() && k < 10; ++k) list += (k ? ", " : "") + foreign[k];
    if (foreign.size() > 10) list += ", ... (" + std::to_string(foreign.size()) + " in all)";
    throw OutputError("--force refuses '" + name + "': it holds what waggle did not write there (" + list +
                      "); move them out or give another --out");
  }
}

namespace {

// The same file: equivalent when both exist, else the same canonical path.
bool same_file(const fs::path& a, const fs::path& b) {
  std::error_code ec;
  if (fs::exists(a, ec) && fs::exists(b, ec)) {
    const bool eq = fs::equivalent(a, b, ec);
    if (!ec) return eq;
  }
  return canonical_or_absolute(a) == canonical_or_absolute(b);
}

}  // namespace

bool file_holds(const fs::path& path, std::string_view needle) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::string head(64 * 1024, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(in.gcount()));
  return head.find(needle) != std::string::npos;
}

void check_output_file(std::string_view option, const fs::path& path, const std::vector<std::string>& inputs,
                       const OutputFileRule& rule) {
  const std::string what = std::string(option) + ": '" + path.string() + "'";
  if (path.empty()) throw OutputError(std::string(option) + ": the file name is empty");
  for (const std::string& in : inputs) {
    if (!in.empty() && same_file(path, in)) {
      throw OutputError(what + " is '" + in + "', an input of this command; it is never overwritten");
    }
  }
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (fs::exists(st)) {
    if (fs::is_directory(st)) throw OutputError(what + " is a folder; give a file name");
    if (!fs::is_regular_file(st)) throw OutputError(what + " exists and is not a regular file; not replaced");
    if (!rule.force && !(rule.ours && rule.ours(path))) {
      throw OutputError(what + " exists and waggle did not write it; " + rule.refusal);
    }
  }
  fs::path parent = path.parent_path();
  if (parent.empty()) parent = ".";
  if (fs::is_directory(parent, ec)) {
    const fs::path probe = parent / (".waggle-probe." + unique_name_part());
    const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0600);
    if (fd < 0) throw OutputError(what + " cannot be written: " + errno_text(errno));
    ::close(fd);
    fs::remove(probe, ec);
  } else if (fs::exists(parent, ec)) {
    throw OutputError(what + ": '" + parent.string() + "' is not a folder");
  }
}

void remove_dead_staging(const fs::path& dir) {
  const fs::path abs = canonical_or_absolute(dir);
  std::string prefix(1, '.');
  prefix += abs.filename().string();
  prefix += ".waggle-staging.";
  prefix += host_part();
  prefix += '.';
  std::error_code ec;
  for (fs::directory_iterator it(abs.parent_path(), ec); !ec && it != fs::directory_iterator(); it.increment(ec)) {
    const std::string n = it->path().filename().string();
    if (n.rfind(prefix, 0) != 0) continue;
    const std::string rest = n.substr(prefix.size());
    const auto dot = rest.find('.');
    if (dot == std::string::npos || dot == 0) continue;
    char* end = nullptr;
    const long pid = std::strtol(rest.c_str(), &end, 10);
    if (end != rest.c_str() + dot || pid <= 0) continue;
    if (::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;  // alive, or not ours to judge
    std::error_code rm;
    fs::remove_all(it->path(), rm);
  }
}

void check_distinct_outputs(const std::vector<std::pair<std::string, fs::path>>& outputs) {
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    for (std::size_t j = i + 1; j < outputs.size(); ++j) {
      if (!outputs[i].second.empty() && same_file(outputs[i].second, outputs[j].second)) {
        throw OutputError(outputs[i].first + " and " + outputs[j].first + " name the same file, '" +
                          outputs[i].second.string() + "'; give each its own");
      }
    }
  }
}

void clear_output_dir(const fs::path& dir) {
  std::error_code ec;
  fs::directory_iterator it(dir, ec);
  if (ec) throw OutputError("cannot read '" + dir.string() + "': " + ec.message());
  for (const auto& entry : it) {
    if (entry.path().filename() == kOutputMarker) continue;
    fs::remove_all(entry.path(), ec);
    if (ec) throw OutputError("cannot clear '" + entry.path().string() + "': " + ec.message());
  }
}

namespace {

// An exclusive advisory lock on the folder `dir`, or OutputError when another
// process holds it. Returns the descriptor that holds it.
int lock_folder(const fs::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) throw OutputError("cannot open output folder '" + dir.string() + "': " + errno_text(errno));
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const int e = errno;
    ::close(fd);
    if (e == EWOULDBLOCK) {
      throw OutputError("output folder '" + dir.string() +
                        "' is being written by another waggle command; wait for it to end, or give another --out");
    }
    throw OutputError("cannot lock output folder '" + dir.string() + "': " + errno_text(e));
  }
  return fd;
}

}  // namespace

namespace {

// fs::create_directories, except that a failure (a name too long, a parent
// that is a file) removes the folders it made on the way, so a refused
// --out leaves nothing behind.
void create_folder_and_parents(const fs::path& dir) {
  std::error_code ec;
  std::vector<fs::path> missing;  // deepest first
  for (fs::path p = dir; !p.empty(); p = p.parent_path()) {
    if (fs::exists(p, ec)) break;
    missing.push_back(p);
    if (p == p.parent_path()) break;
  }
  std::vector<fs::path> made;
  for (auto it = missing.rbegin(); it != missing.rend(); ++it) {
    if (!fs::create_directory(*it, ec) && ec) {
      const std::string why = ec.message();
      for (auto m = made.rbegin(); m != made.rend(); ++m) fs::remove(*m, ec);  // only empty folders go
      throw OutputError("cannot create output folder '" + dir.string() + "': " + why);
    }
    made.push_back(*it);
  }
  if (!fs::is_directory(dir, ec)) throw OutputError("cannot create output folder '" + dir.string() + "': not a folder");
}

}  // namespace

OutputDir OutputDir::open(const fs::path& dir, bool force, const std::vector<std::string>& inputs,
                          std::string_view made_by) {
  if (dir.empty()) throw OutputError("the output folder name is empty");
  OutputDir out;
  out.target_ = dir;
  std::error_code ec;
  const fs::file_status st = fs::status(dir, ec);
  if (fs::exists(st)) {
    if (!fs::is_directory(st)) throw OutputError("output path '" + dir.string() + "' exists and is not a folder");
    out.lock_fd_ = lock_folder(dir);
    const bool empty = fs::is_empty(dir, ec);
    if (ec) throw OutputError("cannot read output folder '" + dir.string() + "': " + ec.message());
    if (!empty) {
      if (!force) {
        throw OutputError("output folder '" + dir.string() +
                          "' already exists and is not empty; use --force to replace it (only a folder waggle "
                          "made), or another --out");
      }
      check_replaceable(dir, inputs);
      remove_dead_staging(dir);
      const fs::path abs = canonical_or_absolute(dir);
      try {
        std::string prefix(1, '.');  // appended piecewise: g++ 12 warns (-Wrestrict) on "." + string
        prefix += abs.filename().string();
        prefix += ".waggle-staging.";
        out.staging_ = make_unique_dir(abs.parent_path(), prefix);
      } catch (const OutputError& e) {
        throw OutputError("cannot create a staging folder beside '" + dir.string() + "' for the new results: " +
                          e.what());
      }
      try {
        write_output_marker(out.staging_, made_by);
      } catch (const OutputError& e) {
        throw OutputError("staging folder beside '" + dir.string() + "' is not writable: " + e.what());
      }
      return out;
    }
  }
  create_folder_and_parents(dir);
  if (out.lock_fd_ < 0) out.lock_fd_ = lock_folder(dir);
  if (has_output_marker(dir) && !fs::is_empty(dir, ec)) {
    // Made and filled by another command between our look and our lock.
    throw OutputError("output folder '" + dir.string() +
                      "' was filled by another command meanwhile; give another --out");
  }
  try {
    write_output_marker(dir, made_by);
  } catch (const OutputError& e) {
    throw OutputError("output folder '" + dir.string() + "' is not writable: " + e.what());
  }
  return out;
}

OutputDir::OutputDir(OutputDir&& other) noexcept
    : target_(std::move(other.target_)), staging_(std::move(other.staging_)), done_(other.done_),
      lock_fd_(other.lock_fd_) {
  other.staging_.clear();
  other.done_ = true;
  other.lock_fd_ = -1;
}

OutputDir::~OutputDir() {
  if (lock_fd_ >= 0) ::close(lock_fd_);  // releases the lock
  if (done_ || staging_.empty()) return;
  std::error_code ec;
  fs::remove_all(staging_, ec);
}

void OutputDir::commit() {
  if (done_) return;
  record_output_names(path());  // what the command wrote, for a later --force
  done_ = true;
  if (staging_.empty()) return;
  const fs::path abs = canonical_or_absolute(target_);
  const fs::path parent = abs.parent_path();
  // One atomic exchange: at every instant `target` is either the whole old or
  // the whole new folder. Afterwards the staging name holds the old results.
  if (::renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, abs.c_str(), RENAME_EXCHANGE) == 0) {
    sync_dir(parent);
    std::error_code ec;
    fs::remove_all(staging_, ec);
    staging_.clear();
    return;
  }
  // File systems without the exchange (NFS, some FUSE): old aside, new in.
  std::string aside_name(1, '.');  // appended piecewise, as above
  aside_name += abs.filename().string();
  aside_name += ".waggle-old.";
  aside_name += unique_name_part();
  const fs::path aside = parent / aside_name;
  if (::rename(abs.c_str(), aside.c_str()) != 0 && errno != ENOENT) {  // ENOENT: the old folder is gone already
    throw OutputError("cannot move the old '" + target_.string() + "' aside (" + errno_text(errno) +
                      "); the new results are in '" + staging_.string() + "'");
  }
  if (::rename(staging_.c_str(), abs.c_str()) != 0) {
    const int e = errno;
    const bool restored = ::rename(aside.c_str(), abs.c_str()) == 0;
    throw OutputError("cannot move the new results into '" + target_.string() + "' (" + errno_text(e) +
                      "); they are in '" + staging_.string() + "', the old results " +
                      (restored ? "are back in place" : "in '" + aside.string() + "'"));
  }
  sync_dir(parent);
  std::error_code ec;
  fs::remove_all(aside, ec);
  staging_.clear();
}

bool have_gnuplot() { return std::system("command -v gnuplot >/dev/null 2>&1") == 0; }

std::string gnuplot_output_lines(const std::string& output) {
  return "if (!exists(\"outfile\")) outfile = " + gnuplot_quote(output) + "\nset output outfile\n";
}

std::optional<std::string> run_gnuplot(const fs::path& dir, const std::string& script, const std::string& output) {
  const std::string tmp = output + ".tmp." + unique_name_part();
  const std::string cmd = "cd " + shell_quote(dir.string()) + " && gnuplot -e " +
                          shell_quote("outfile = " + gnuplot_quote(tmp)) + " " + shell_quote(script) +
                          " >/dev/null 2>&1";
  const int status = std::system(cmd.c_str());
  std::error_code ec;
  if (status != 0) {
    fs::remove(dir / tmp, ec);
    return "gnuplot failed on " + script;
  }
  fs::rename(dir / tmp, dir / output, ec);
  if (ec) {
    std::error_code ignore;
    fs::remove(dir / tmp, ignore);
    return "gnuplot drew " + script + " but '" + (dir / output).string() + "' cannot be written: " + ec.message();
  }
  return std::nullopt;
}

}  // namespace waggle::experiment
