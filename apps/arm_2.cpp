#include "cli.hpp"
int armxfer::cli::run_arm2(const std::string& cmd, const Args& a) { return run_for_arm<2>(cmd, a); }
