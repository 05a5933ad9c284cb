/* Text on the command channel without printf (cmd_text.h). */
#include "cmd_text.h"

#include <stddef.h>

#include "board.h"

void put(const char *s)
{
    size_t n = 0;
    while (s[n])
        n++;
    board_cmd_write(s, n);
}

void put_u(uint32_t v)
{
    char b[11];
    int i = 10;
    b[i] = 0;
    do {
        b[--i] = (char)('0' + v % 10);
        v /= 10;
    } while (v);
    put(b + i);
}
