#include "cli.hpp"
int armxfer::cli::run_arm3(const std::string& cmd, const Args& a) { return run_for_arm<3>(cmd, a); }
