/* The foot-sensor node's control table (a Dynamixel-style device, ID 100, answering
 * PING, READ and WRITE in both protocols). Defined in hexapod/bus/tables.py; this copy
 * is proven equal by tests/test_bus.py. Little-endian registers. */
#ifndef FOOTNODE_H
#define FOOTNODE_H

#define NODE_ID 100
#define NODE_MODEL 0x4858           /* "HX" */
#define NODE_FIRMWARE 1
#define NODE_ADDR_MODEL_NUMBER 0    /* 2 bytes */
#define NODE_ADDR_FIRMWARE_VERSION 2
#define NODE_ADDR_ID 3
#define NODE_ADDR_BAUD_RATE 4
#define NODE_ADDR_RETURN_DELAY 5
#define NODE_ADDR_STATUS_RETURN_LEVEL 6
#define NODE_STATUS_RETURN_DEFAULT 1 /* answers PING and READ, never writes */
#define NODE_ADDR_FORCES 24         /* six int16, RF RM RH LF LM LH, 0.01 N */
#define NODE_ADDR_RPY 36            /* three int16, 1e-4 rad */
#define NODE_ADDR_IR 42             /* six uint16, mm, leg order (ours) */
#define NODE_SENSORS_LEN 30         /* forces, attitude and IR in one read */
#define NODE_SIZE 54
#define NODE_FORCE_NONE (-32768)    /* no reading */
#define NODE_FORCE_UNIT 0.01        /* N per count */
#define NODE_ANGLE_NONE (-32768)    /* no reading */
#define NODE_ANGLE_UNIT 1e-4        /* rad per count */
#define NODE_IR_NONE 0xFFFF         /* nothing in range */

#endif
