// mf::port::replace_file / open_stream_output / output_target_ok (port/os output_file.hpp): a
// fresh unpredictable temporary name, links never followed, non-regular files never replaced or
// truncated, the target untouched and no temporary file left on any failure.
#include <catch2/catch.hpp>

#include <dirent.h>
#include <fcntl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "motionflow/port/output_file.hpp"

namespace {

// A fresh, empty directory for one test case.
std::string fresh_dir(const std::string& name) {
  const std::string d = "output_file_test_" + name;
  REQUIRE(std::system(("rm -rf " + d + " && mkdir " + d).c_str()) == 0);
  return d;
}
std::string slurp(const std::string& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
void put(const std::string& p, const std::string& text) { std::ofstream(p) << text; }
std::vector<std::string> names_in(const std::string& d) {
  std::vector<std::string> v;
  DIR* dir = opendir(d.c_str());
  REQUIRE(dir != nullptr);
  while (const dirent* e = readdir(dir))
    if (std::strcmp(e->d_name, ".") != 0 && std::strcmp(e->d_name, "..") != 0) v.emplace_back(e->d_name);
  closedir(dir);
  std::sort(v.begin(), v.end());
  return v;
}
bool replace(const std::string& path, const std::string& text, std::string* error) {
  return mf::port::replace_file(path, text.data(), text.size(), error);
}

}  // namespace

TEST_CASE("replace_file: creates and replaces regular files, mode 0666 minus the umask, no temporary left",
          "[port][output]") {
  const std::string d = fresh_dir("create");
  std::string err;
  const mode_t old = umask(022);
  REQUIRE(replace(d + "/a.csv", "one\n", &err));
  umask(old);
  CHECK(slurp(d + "/a.csv") == "one\n");
  struct stat st;
  REQUIRE(lstat((d + "/a.csv").c_str(), &st) == 0);
  CHECK((st.st_mode & 07777) == 0644);
  REQUIRE(replace(d + "/a.csv", "two\n", &err));
  CHECK(slurp(d + "/a.csv") == "two\n");
  REQUIRE(replace(d + "/empty", "", &err));
  CHECK(slurp(d + "/empty").empty());
  CHECK(names_in(d) == std::vector<std::string>{"a.csv", "empty"});
}

TEST_CASE("replace_file: a link at the old fixed temporary name PATH.tmp is not touched", "[port][output]") {
  const std::string d = fresh_dir("oldtmp");
  put(d + "/victim", "precious");
  REQUIRE(symlink("victim", (d + "/o.csv.tmp").c_str()) == 0);
  std::string err;
  REQUIRE(replace(d + "/o.csv", "new\n", &err));
  CHECK(slurp(d + "/victim") == "precious");
  CHECK(slurp(d + "/o.csv") == "new\n");
}

TEST_CASE("replace_file: a symlink, directory, FIFO or device at the target is refused and left as it is",
          "[port][output]") {
  const std::string d = fresh_dir("refuse");
  put(d + "/victim", "precious");
  REQUIRE(symlink("victim", (d + "/link").c_str()) == 0);
  REQUIRE(symlink("nowhere", (d + "/dangling").c_str()) == 0);
  REQUIRE(mkdir((d + "/dir").c_str(), 0755) == 0);
  REQUIRE(mkfifo((d + "/fifo").c_str(), 0644) == 0);
  struct Case {
    std::string path, says;
  };
  std::vector<Case> cases = {{d + "/link", "is a symbolic link: refused"},
                             {d + "/dangling", "is a symbolic link: refused"},
                             {d + "/dir", "is a directory, not a regular file"},
                             {d + "/fifo", "is a FIFO, not a regular file"},
                             {"/dev/null", "is a character device, not a regular file"}};
  for (const Case& c : cases) {
    INFO(c.path);
    std::string err;
    CHECK_FALSE(replace(c.path, "x", &err));
    CHECK(err.find(c.path + ": " + c.says) == 0);
    err.clear();
    CHECK_FALSE(mf::port::output_target_ok(c.path, &err));
    CHECK(err.find(c.says) != std::string::npos);
    err.clear();
    CHECK(mf::port::open_stream_output(c.path, &err) == -1);
    CHECK(err.find(c.path + ": " + c.says) == 0);
  }
  CHECK(slurp(d + "/victim") == "precious");
  struct stat st;
  REQUIRE(lstat((d + "/link").c_str(), &st) == 0);
  CHECK(S_ISLNK(st.st_mode));
  REQUIRE(lstat((d + "/fifo").c_str(), &st) == 0);
  CHECK(S_ISFIFO(st.st_mode));
  REQUIRE(lstat("/dev/null", &st) == 0);
  CHECK(S_ISCHR(st.st_mode));
  CHECK(names_in(d) == std::vector<std::string>{"dangling", "dir", "fifo", "link", "victim"});
}

TEST_CASE("replace_file: a failed write leaves the target as it was and removes the temporary file",
          "[port][output]") {
  const std::string d = fresh_dir("fail");
  put(d + "/keep.csv", "old\n");
  // Files may grow to 16 bytes: the write of 4096 fails with EFBIG (SIGXFSZ ignored).
  struct rlimit was;
  REQUIRE(getrlimit(RLIMIT_FSIZE, &was) == 0);
  const auto old_handler = std::signal(SIGXFSZ, SIG_IGN);
  struct rlimit small = was;
  small.rlim_cur = 16;
  REQUIRE(setrlimit(RLIMIT_FSIZE, &small) == 0);
  std::string err;
  const bool ok = replace(d + "/keep.csv", std::string(4096, 'x'), &err);
  REQUIRE(setrlimit(RLIMIT_FSIZE, &was) == 0);
  std::signal(SIGXFSZ, old_handler);
  CHECK_FALSE(ok);
  CHECK(err.find(d + "/keep.csv: write failed: " + std::strerror(EFBIG)) == 0);
  CHECK(slurp(d + "/keep.csv") == "old\n");
  CHECK(names_in(d) == std::vector<std::string>{"keep.csv"});
  // A directory that does not exist: the errno text.
  err.clear();
  CHECK_FALSE(replace(d + "/no/such.csv", "x", &err));
  CHECK(err.find(std::strerror(ENOENT)) != std::string::npos);
  // Below a regular file (ENOTDIR, which root gets too).
  err.clear();
  CHECK_FALSE(replace(d + "/keep.csv/x", "x", &err));
  CHECK(err.find(std::strerror(ENOTDIR)) != std::string::npos);
}

TEST_CASE("open_stream_output: creates or truncates a regular file, blocking, write-only", "[port][output]") {
  const std::string d = fresh_dir("stream");
  put(d + "/log.csv", "old contents that are longer\n");
  std::string err;
  const int fd = mf::port::open_stream_output(d + "/log.csv", &err);
  REQUIRE(fd >= 0);
  CHECK((fcntl(fd, F_GETFL) & (O_NONBLOCK | O_ACCMODE)) == O_WRONLY);
  REQUIRE(write(fd, "new\n", 4) == 4);
  close(fd);
  CHECK(slurp(d + "/log.csv") == "new\n");
  const int fd2 = mf::port::open_stream_output(d + "/fresh.csv", &err);
  REQUIRE(fd2 >= 0);
  close(fd2);
  CHECK(slurp(d + "/fresh.csv").empty());
}

TEST_CASE("file_type_name names every kind of file", "[port][output]") {
  CHECK(std::string(mf::port::file_type_name(S_IFREG)) == "a regular file");
  CHECK(std::string(mf::port::file_type_name(S_IFDIR)) == "a directory");
  CHECK(std::string(mf::port::file_type_name(S_IFLNK)) == "a symbolic link");
  CHECK(std::string(mf::port::file_type_name(S_IFIFO)) == "a FIFO");
  CHECK(std::string(mf::port::file_type_name(S_IFCHR)) == "a character device");
  CHECK(std::string(mf::port::file_type_name(S_IFBLK)) == "a block device");
  CHECK(std::string(mf::port::file_type_name(S_IFSOCK)) == "a socket");
}
