/* Text on the command channel (board_cmd_write) without printf, which would pull in most
 * of newlib: the firmware's telemetry (main.c) and the check images' reports. */
#ifndef CMD_TEXT_H
#define CMD_TEXT_H

#include <stdint.h>

void put(const char *s);  /* a NUL-terminated string */
void put_u(uint32_t v);   /* an unsigned integer, in decimal */

#endif
