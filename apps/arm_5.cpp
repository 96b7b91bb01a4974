#include "cli.hpp"
int armxfer::cli::run_arm5(const std::string& cmd, const Args& a) { return run_for_arm<5>(cmd, a); }
