#include "cli.hpp"
int armxfer::cli::run_arm4(const std::string& cmd, const Args& a) { return run_for_arm<4>(cmd, a); }
