#pragma once
// How a database is opened for reading only, shared by Database::open and merge's ATTACH of a source.
#include <string>

namespace volperf::store {

// file: URI for a connection that must neither write `path` nor create any file beside it.
// A WAL-mode database without a write-ahead log holds every committed transaction in the main file (the
// last connection to close checkpoints and removes the log), yet SQLite would still create the -wal and
// -shm files to read it: that fails in a read-only folder and litters a merge source. immutable=1 reads
// it without them (and without locks: a writer that starts in the same instant is not seen). With a log
// present (a writer is active, or one was killed) the log must be read: mode=ro, through its existing
// -shm ("Read-Only WAL databases" in SQLite's wal.html). Throws Error(Database) when the log exists but
// its -shm does not, since reading it would create one.
std::string read_only_uri(const std::string& path);

// file: URI for a read-write connection (the same escaping, no parameters).
std::string file_uri(const std::string& path);

}  // namespace volperf::store
