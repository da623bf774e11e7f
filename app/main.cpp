// fchps: the command-line program (app/cli.hpp).
#include <iostream>

#include "fchps/app/cli.hpp"

int main(int argc, char** argv) { return fchps::fchps_main(argc, argv, std::cout, std::cerr); }
