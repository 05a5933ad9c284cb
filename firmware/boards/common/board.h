/* The small board API: all a board implements, all main.c may call. Boards know nothing
 * of the controller; the controller knows nothing of boards. */
#ifndef BOARD_H
#define BOARD_H

#include <stddef.h>
#include <stdint.h>

void board_init(void);
/* wait for the next control tick; 0 when the loop should end (scripted boards) */
int board_tick_wait(void);
/* the servo bus (RS-485, half duplex: the board switches direction) */
void board_bus_write(const uint8_t *p, size_t n);
int board_bus_getc(uint8_t *c, uint32_t timeout_us); /* 1 if a byte came in time */
/* foot forces from board-wired sensors, N; 0 if this board has none (then the loop
 * reads the foot-sensor node on the bus) */
int board_forces(double force[6]);
/* the command channel (second UART): non-blocking read, blocking write */
int board_cmd_getc(uint8_t *c);
void board_cmd_write(const char *s, size_t n);
/* a free-running 32-bit count for measuring cost (0 if the board has none) and how many
 * instructions one count is worth */
uint32_t board_cycles(void);
uint32_t board_cycles_scale(void);
/* the stall watchdog: the loop kicks it every tick; the tick interrupt counts ticks
 * without a kick and board_stalled() reports a stall (then clears it) */
void board_watchdog_kick(void);
int board_stalled(void);
/* 1 if the last reset was the hardware watchdog's (the loop then starts in the safe
 * stance and waits for "r"); 0 on boards without one */
int board_watchdog_reset(void);
void board_exit(int code);

#endif
