#pragma once
// Entry point of the command line, kept apart from command.hpp so main.cpp need not parse CLI11.
namespace volperf::cli {
int run(int argc, char** argv);
}
