#include "host/io/file_lock.h"

#include <cerrno>
#include <cstring>
#include <string>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

namespace emovae::io {

FileLock::FileLock(const std::filesystem::path& path, const std::string& what) : lock_path_(path.string() + ".lock") {
  for (;;) {
    fd_ = ::open(lock_path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0)
      throw std::runtime_error(lock_path_.string() + ": cannot create the lock file (" + std::strerror(errno) + ")");
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      if (errno == EWOULDBLOCK) break;  // held by another process
      const std::string why = std::strerror(errno);
      ::close(fd_);
      fd_ = -1;
      throw std::runtime_error(lock_path_.string() + ": cannot lock the lock file (" + why + ")");
    }
    // Ours: but if the holder unlinked the file between our open and our lock, the lock is on a
    // file no one else will find; take the one at the path instead.
    struct stat held {}, named {};
    if (::fstat(fd_, &held) == 0 && ::stat(lock_path_.c_str(), &named) == 0 && held.st_ino == named.st_ino &&
        held.st_dev == named.st_dev) {
      const std::string pid = std::to_string(::getpid()) + "\n";
      if (::ftruncate(fd_, 0) == 0) (void)!::pwrite(fd_, pid.data(), pid.size(), 0);
      return;
    }
    ::close(fd_);
  }
  char holder[32] = {};
  const ssize_t n = ::pread(fd_, holder, sizeof holder - 1, 0);
  ::close(fd_);
  fd_ = -1;
  std::string pid = n > 0 ? std::string(holder, size_t(n)) : "";
  while (!pid.empty() && (pid.back() == '\n' || pid.back() == ' ')) pid.pop_back();
  throw FileBusy(path.string() + ": another process" + (pid.empty() ? "" : " (pid " + pid + ")") + " is " + what +
                 " it (it holds " + lock_path_.string() + "); wait for it to finish, or choose another file");
}

FileLock::~FileLock() {
  if (fd_ < 0) return;
  // Unlinked while still held: a process that opened it meanwhile holds a lock on a file no one
  // else will find, and the next one starts a new file.
  ::unlink(lock_path_.c_str());
  ::close(fd_);
}

}  // namespace emovae::io
