#include "cli/cmd.h"
int stance_cmd_plot(int argc, char **argv) { (void)argc; (void)argv; return 2; }
