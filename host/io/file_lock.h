#pragma once
// A file one process writes at a time: `PATH.lock` is held (flock) for the lock's lifetime, and
// a second process asking for it is refused at once, naming the file and the holder's process id.
// The kernel frees the lock when its process ends, however it ends.
#include <filesystem>
#include <stdexcept>

namespace emovae::io {

class FileBusy : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class FileLock {
 public:
  // Throws FileBusy where another process holds it (`what`: what that process does, for the message).
  FileLock(const std::filesystem::path& path, const std::string& what);
  ~FileLock();
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;

 private:
  std::filesystem::path lock_path_;
  int fd_ = -1;
};

}  // namespace emovae::io
