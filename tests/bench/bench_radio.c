/*
 * bench_radio.c - what the link delivers through the simulated channel.
 *
 * A robot with an endless supply of new nodes (the worst case for the
 * link: every answer full) runs for 120 simulated seconds per setting of
 * loss and corruption, at the default 1200 B/s air rate.  Prints the
 * nodes delivered (acknowledged) per second, the goodput in message bytes
 * per second seen by the monitor, and the retransmissions.  Figures only.
 */
#include <stdio.h>
#include <string.h>

#include "sim/run/radio.h"

typedef struct Count {
    uint32_t nodes, bytes;
} Count;

static void on_msg(void *user, int event, const LinkMsg *m, uint32_t now)
{
    (void)now;
    Count *c = user;
    if (event == LINK_EV_MESSAGE && m->type == LINK_MSG_NODE) {
        c->nodes++;
        c->bytes += 1 + LINK_LEN_NODE;
    }
}

int main(void)
{
    const double losses[] = {0.0, 0.1, 0.2, 0.3}, corrupts[] = {0.0, 0.001, 0.01};
    const uint32_t T = 120000;
    printf("bench_radio: bandwidth 1200 B/s, latency 5 ms, turnaround 5 ms, %u s per row\n", T / 1000);
    printf("bench_radio:  loss corrupt  nodes/s  goodput B/s  retransmissions  crc_errors  node_resends\n");
    for (size_t i = 0; i < sizeof losses / sizeof losses[0]; i++) {
        for (size_t j = 0; j < sizeof corrupts / sizeof corrupts[0]; j++) {
            RadioConfig rc = radio_config_default();
            rc.loss = losses[i];
            rc.corrupt = corrupts[j];
            char err[128];
            Radio *r = radio_new(&rc, err, sizeof err);
            if (r == NULL) return 1;
            Count c = {0, 0};
            radio_set_monitor(r, on_msg, &c);
            uint16_t id = 0;
            for (uint32_t t = 0; t < T; t++) {
                if (link_robot_nodes_pending(radio_robot(r)) < 4) {
                    RobotNode n;
                    memset(&n, 0, sizeof n);
                    n.id = id++;
                    n.type = ROBOT_NODE_LANDMARK;
                    link_robot_send_node(radio_robot(r), &n);
                }
                radio_step(r, t, err, sizeof err);
            }
            const LinkRobotStats *rs = &radio_robot(r)->stats;
            const LinkMaster *m = radio_master(r);
            printf("bench_radio: %5.2f %7.3f %8.1f %12.1f %16u %11u %13u\n", rc.loss, rc.corrupt,
                   rs->nodes_acked * 1000.0 / T, c.bytes * 1000.0 / T, (unsigned)m->stats.retransmissions,
                   (unsigned)m->dec.stats.crc_errors, (unsigned)rs->node_resends);
            radio_close(r, err, sizeof err);
        }
    }
    return 0;
}
