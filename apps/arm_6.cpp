#include "cli.hpp"
int armxfer::cli::run_arm6(const std::string& cmd, const Args& a) { return run_for_arm<6>(cmd, a); }
