/* cli.h — the headless subcommands of tracemove (hint, predict, animate). */
#ifndef TM_CLI_H
#define TM_CLI_H

#include <stdio.h>

/* Runs argv[1]'s subcommand and returns its exit status, or −1 when
 * argv[1] is not a subcommand (the station starts instead). */
int tm_cli_main(int argc, char **argv);
/* Lists the subcommands, one usage line each (for tracemove --help). */
void tm_cli_print_commands(FILE *out);
#endif
