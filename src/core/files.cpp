#include "itasc/core/files.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <sys/statfs.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <list>
#include <mutex>
#include <utility>

#include "itasc/core/source.hpp"

namespace itasc {
namespace fs = std::filesystem;

std::string_view file_status_name(FileStatus s) {
  switch (s) {
    case FileStatus::Ok:
      return "ok";
    case FileStatus::Empty:
      return "empty file name";
    case FileStatus::ContainsNul:
      return "NUL in file name";
    case FileStatus::Outside:
      return "outside the model's folder";
    case FileStatus::NotFound:
      return "no such file";
    case FileStatus::NotRegular:
      return "not a regular file";
    case FileStatus::TooLarge:
      return "file too large";
    case FileStatus::Unreadable:
      return "unreadable file";
  }
  return "?";
}

namespace {

// realpath(3), or nullopt (errno set).
std::optional<std::string> real_path(const std::string& p) {
  char buf[PATH_MAX];
  if (::realpath(p.c_str(), buf) == nullptr) return std::nullopt;
  return std::string(buf);
}

// The canonical form of a path that may not exist: symlinks resolved, component by component,
// as far as they exist (a dangling link to ../x counts as ../x), the rest taken as written.
std::string canonical_or_lexical(const std::string& p, int depth = 0) {
  std::error_code ec;
  const fs::path abs = fs::absolute(p, ec);
  if (ec || depth > 40) return fs::path(p).lexically_normal().string();
  fs::path cur = abs.root_path();
  const fs::path rel = abs.relative_path();
  for (auto it = rel.begin(); it != rel.end(); ++it) {
    const fs::path& c = *it;
    if (c.empty() || c == ".") continue;
    if (c == "..") {
      cur = cur.parent_path();
      continue;
    }
    const fs::path next = cur / c;
    struct stat st {};
    if (::lstat(next.c_str(), &st) == 0 && S_ISLNK(st.st_mode)) {
      fs::path target = fs::read_symlink(next, ec);
      if (ec) return next.lexically_normal().string();
      if (target.is_relative()) target = cur / target;
      for (auto rest = std::next(it); rest != rel.end(); ++rest) target /= *rest;
      return canonical_or_lexical(target.string(), depth + 1);
    }
    cur = next;
  }
  return cur.lexically_normal().string();
}

std::string size_text(std::size_t bytes) {
  if (bytes >= (std::size_t{1} << 20) && bytes % (std::size_t{1} << 20) == 0) {
    return std::to_string(bytes >> 20) + " MiB";
  }
  return std::to_string(bytes) + " bytes";
}

// Pseudo file systems whose "regular" files are generated on reading, may be endless or tell
// secrets of the machine (/proc/self/environ): never a model's file.
bool pseudo_file_system(int fd) {
  struct statfs sfs {};
  if (::fstatfs(fd, &sfs) != 0) return false;
  switch (static_cast<unsigned long>(sfs.f_type)) {
    case 0x9fa0UL:      // proc
    case 0x62656572UL:  // sysfs
    case 0x64626720UL:  // debugfs
    case 0x74726163UL:  // tracefs
    case 0x63677270UL:  // cgroup2
    case 0x27e0ebUL:    // cgroup
    case 0x73636673UL:  // securityfs
    case 0x62656570UL:  // configfs
    case 0x6e736673UL:  // nsfs
      return true;
    default:
      return false;
  }
}

const char* kind_of(mode_t mode) {
  if (S_ISDIR(mode)) return "a folder";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISSOCK(mode)) return "a socket";
  if (S_ISCHR(mode) || S_ISBLK(mode)) return "a device";
  return "not a regular file";
}

// What diagnostics may quote: the text of every file read_text_file read, most recent last.
class Remembered {
 public:
  void put(const std::string& path, std::string text) {
    auto shared = std::make_shared<const std::string>(std::move(text));
    std::lock_guard<std::mutex> lock(mu_);
    for (auto it = files_.begin(); it != files_.end(); ++it) {
      if (it->first == path) {
        bytes_ -= it->second->size();
        files_.erase(it);
        break;
      }
    }
    bytes_ += shared->size();
    files_.emplace_back(path, std::move(shared));
    while (files_.size() > 1 && (bytes_ > kMaxBytes || files_.size() > kMaxFiles)) {
      bytes_ -= files_.front().second->size();
      files_.pop_front();
    }
  }
  std::shared_ptr<const std::string> get(const std::string& path) {
    std::lock_guard<std::mutex> lock(mu_);
    for (auto it = files_.rbegin(); it != files_.rend(); ++it) {
      if (it->first == path) return it->second;
    }
    return nullptr;
  }

 private:
  static constexpr std::size_t kMaxBytes = std::size_t{64} << 20;
  static constexpr std::size_t kMaxFiles = 512;
  std::mutex mu_;
  std::list<std::pair<std::string, std::shared_ptr<const std::string>>> files_;
  std::size_t bytes_ = 0;
};

Remembered& remembered() {
  static Remembered r;
  return r;
}

}  // namespace

FileScope FileScope::for_model(std::string_view model_dir) {
  FileScope s;
  s.add_root(model_dir);
  const std::string data = data_dir();
  s.add_root(data + "/robots");
  s.add_root(data + "/fsm");
  return s;
}

void FileScope::add_root(std::string_view dir) {
  std::string d = dir.empty() ? std::string(".") : std::string(dir);
  if (d.find('\0') != std::string::npos) return;
  std::string c = canonical_or_lexical(d);
  while (c.size() > 1 && c.back() == '/') c.pop_back();
  for (const std::string& r : roots_) {
    if (r == c) return;
  }
  roots_.push_back(std::move(c));
}

bool FileScope::contains(std::string_view real) const {
  for (const std::string& r : roots_) {
    if (real == r) return true;
    if (real.size() > r.size() && real.compare(0, r.size(), r) == 0 &&
        (r == "/" || real[r.size()] == '/')) {
      return true;
    }
  }
  return false;
}

// A name as written, for messages: a NUL shown as \x00 (C strings would end there).
static std::string shown_name(std::string_view name) {
  std::string out;
  for (const char c : name) {
    if (c == '\0') {
      out += "\\x00";
    } else {
      out += c;
    }
  }
  return out;
}

FileRef resolve_model_file(std::string_view ref, std::string_view base_dir,
                           const FileScope& scope) {
  FileRef out;
  const std::string written = shown_name(ref);
  auto fail = [&](FileStatus st, std::string message, std::string help = {}) {
    out.status = st;
    out.message = std::move(message);
    out.help = std::move(help);
    return out;
  };
  if (ref.find('\0') != std::string_view::npos) {
    return fail(FileStatus::ContainsNul, "file name '" + written + "' contains a NUL byte",
                "a file name is text without NUL characters");
  }
  std::string_view rest = ref;
  if (rest.substr(0, 7) == "file://") rest.remove_prefix(7);
  if (rest.empty()) {
    return fail(FileStatus::Empty, "empty file name" + (ref.empty() ? "" : " '" + written + "'"),
                "write file://name.ext, relative to the model's folder");
  }
  fs::path p{std::string(rest)};
  if (p.is_relative() && !base_dir.empty()) p = fs::path(std::string(base_dir)) / p;
  out.path = p.lexically_normal().string();
  if (out.path.size() > 1 && out.path.back() == '/') out.path.pop_back();  // "dir/." is "dir/"
  const std::string outside_help =
      "a model reads files only inside its own folder (and the shipped robots/ and fsm/ "
      "folders); copy the file next to the model";
  const std::optional<std::string> real = real_path(out.path);
  if (!real) {
    const int err = errno;
    // Whether a missing file would have been inside: a model may not probe what exists elsewhere.
    if (!scope.contains(canonical_or_lexical(out.path))) {
      return fail(FileStatus::Outside, "file '" + written + "' is outside the model's folder",
                  outside_help);
    }
    if (err == ENOENT || err == ENOTDIR) {
      return fail(FileStatus::NotFound, "no such file '" + out.path + "'");
    }
    return fail(FileStatus::Unreadable,
                "cannot resolve file '" + out.path + "': " + std::strerror(err));
  }
  if (!scope.contains(*real)) {
    return fail(FileStatus::Outside, "file '" + written + "' is outside the model's folder",
                outside_help);
  }
  struct stat st {};
  if (::stat(real->c_str(), &st) != 0) {
    return fail(FileStatus::Unreadable,
                "cannot read file '" + out.path + "': " + std::strerror(errno));
  }
  if (!S_ISREG(st.st_mode)) {
    return fail(FileStatus::NotRegular,
                "'" + out.path + "' is " + kind_of(st.st_mode) + ", not a file");
  }
  if (static_cast<std::uintmax_t>(st.st_size) > kMaxFileBytes) {
    return fail(FileStatus::TooLarge,
                "file '" + out.path + "' is larger than " + size_text(kMaxFileBytes),
                "a model's files are kilobytes; is this the right file?");
  }
  return out;
}

std::optional<std::string> resolve_model_file(std::string_view ref, std::string_view base_dir,
                                              const FileScope& scope, const std::string& what,
                                              const SourceRegion& where, Diagnostics& diags) {
  FileRef r = resolve_model_file(ref, base_dir, scope);
  if (r.ok()) return std::move(r.path);
  diags.error(what, std::move(r.message), where, std::move(r.help));
  return std::nullopt;
}

namespace {
thread_local const std::map<std::string, std::string>* t_open_buffers = nullptr;

const std::string* open_buffer(const std::string& path) {
  if (t_open_buffers == nullptr) return nullptr;
  char* real = ::realpath(path.c_str(), nullptr);
  if (real == nullptr) return nullptr;
  const std::string key(real);
  std::free(real);
  const auto it = t_open_buffers->find(key);
  return it == t_open_buffers->end() ? nullptr : &it->second;
}
}  // namespace

OpenBuffers::OpenBuffers(const std::map<std::string, std::string>* by_canonical_path)
    : previous_(t_open_buffers) {
  t_open_buffers = by_canonical_path;
}
OpenBuffers::~OpenBuffers() { t_open_buffers = previous_; }

FileText read_text_file(const std::string& path, std::size_t max_bytes) {
  FileText out;
  auto fail = [&](FileStatus st, std::string message) {
    out.status = st;
    out.message = std::move(message);
    out.text.clear();
    return out;
  };
  if (path.empty()) return fail(FileStatus::Empty, "empty file name");
  if (path.find('\0') != std::string::npos) {
    return fail(FileStatus::ContainsNul,
                "file name '" + shown_name(path) + "' contains a NUL byte");
  }
  // O_NONBLOCK: opening a FIFO must not wait for a writer (it is refused right after).
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
  if (fd < 0) {
    const int err = errno;
    if (err == ENOENT || err == ENOTDIR)
      return fail(FileStatus::NotFound, "no such file '" + path + "'");
    return fail(FileStatus::Unreadable, "cannot read '" + path + "': " + std::strerror(err));
  }
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    return fail(FileStatus::Unreadable, "cannot read '" + path + "': " + std::strerror(errno));
  }
  if (!S_ISREG(st.st_mode)) {
    return fail(FileStatus::NotRegular,
                "'" + path + "' is " + kind_of(st.st_mode) + ", not a file");
  }
  if (pseudo_file_system(fd)) {
    return fail(FileStatus::NotRegular,
                "'" + path + "' is a file of the system (/proc, /sys), not a model's file");
  }
  const std::string too_large = "'" + path + "' is larger than " + size_text(max_bytes);
  if (const std::string* buffer = open_buffer(path)) {
    if (buffer->size() > max_bytes) return fail(FileStatus::TooLarge, too_large);
    out.text = *buffer;
    remembered().put(path, out.text);
    return out;
  }
  if (static_cast<std::uintmax_t>(st.st_size) > max_bytes)
    return fail(FileStatus::TooLarge, too_large);
  out.text.reserve(static_cast<std::size_t>(st.st_size));
  char buf[16384];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0) {
      if (errno == EINTR) continue;
      return fail(FileStatus::Unreadable, "cannot read '" + path + "': " + std::strerror(errno));
    }
    if (n == 0) break;
    // The size may grow while reading (a file being written): the cap holds anyway.
    if (out.text.size() + static_cast<std::size_t>(n) > max_bytes) {
      return fail(FileStatus::TooLarge, too_large);
    }
    out.text.append(buf, static_cast<std::size_t>(n));
  }
  remembered().put(path, out.text);
  return out;
}

std::optional<std::string> read_model_file(const std::string& path, const std::string& what,
                                           const SourceRegion& where, Diagnostics& diags,
                                           std::size_t max_bytes) {
  FileText t = read_text_file(path, max_bytes);
  if (t.ok()) return std::move(t.text);
  diags.error(what, std::move(t.message), where.known() ? where : SourceRegion{path, 0, 0});
  return std::nullopt;
}

std::shared_ptr<const std::string> remembered_text(const std::string& path) {
  return remembered().get(path);
}

}  // namespace itasc
