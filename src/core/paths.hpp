#pragma once
// Where volperf's shipped data and its default database are, in a checkout and in an installed tool (the kit's
// and the .deb's layout: bin/volperf beside share/volperf/, cmake/Packaging.cmake), so a user can run it from
// any folder.
#include <string>

namespace volperf::paths {

// The folder of the running executable (/proc/self/exe), or "" where it cannot be read.
std::string executable_dir();

// A shipped file or folder named as in the source tree (e.g. "db/volumes"): under the working directory when
// it exists there (a checkout, or a folder set up like one), else under the executable's ../share/volperf/
// when it exists there, else `relative` as given (so an error names what was looked for).
std::string shipped(const std::string& relative);

// The database commands use without --db or VOLPERF_DB: db/volperf.sqlite where the working directory has a
// db/ folder (a checkout: what scripts/setup fills), else $XDG_DATA_HOME/volperf/volperf.sqlite (by default
// ~/.local/share/volperf/volperf.sqlite; the home folder from the password database where HOME is unset), its
// folder created.
std::string default_database();

}  // namespace volperf::paths
