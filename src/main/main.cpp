#include "cli/run.hpp"

int main(int argc, char** argv) { return volperf::cli::run(argc, argv); }
