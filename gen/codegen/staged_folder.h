#pragma once
// A folder made whole beside its destination and moved into place in one rename (issue 12 item 3): a run
// that is interrupted or fails leaves what was there before untouched, and the new folder appears at
// once or not at all. `amcgen all` builds its whole output (design, packages with their build trees,
// reports) in one.
#include <string>

namespace amcgen::codegen {

class StagedFolder {
 public:
  /// Creates the empty folder "<parent>/.<name>.staging-<pid>" beside `dest` (creating the parent),
  /// after removing the staging folders beside `dest` whose process no longer runs (an interrupted run's).
  /// Throws std::runtime_error naming the folder when it cannot be made.
  explicit StagedFolder(const std::string& dest);
  /// Removes the staging folder unless it was committed.
  ~StagedFolder();
  StagedFolder(const StagedFolder&) = delete;
  StagedFolder& operator=(const StagedFolder&) = delete;

  /// The staging folder, where the run writes.
  const std::string& path() const { return path_; }
  /// Moves the staging folder to `where` (any path on the same file system; its parent is created).
  /// When `where` exists it is exchanged with the staging folder in one renameat2(RENAME_EXCHANGE), so
  /// that either the old or the new folder is at `where` at every instant, and the old one is then
  /// removed; where the file system cannot exchange, the old folder is first renamed aside. Throws
  /// std::runtime_error, leaving `where` as it was.
  void commit(const std::string& where);

 private:
  std::string path_;
  bool committed_ = false;
};

}  // namespace amcgen::codegen
