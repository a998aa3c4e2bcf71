/* The commands of docs/protocol.md (version 3) and the device-side safety state.
 *
 * Each handler checks its arguments in the protocol's order (bad arguments, bus
 * index, bus mode, missing reset), runs, and either appends its reply fields or
 * returns an error code with a detail; the link turns motor and power off after
 * every error. To add a command: write a handler and add one line to COMMANDS.
 */
#include "commands.h"

#include "board.h"
#include "clock.h"
#include "motor.h"
#include "onewire.h"
#include "power.h"

#include <avr/sleep.h>
#include <stdlib.h>
#include <string.h>

#define MAX_OW_BYTES 32
#define MAX_TRIPLETS 64
#define MAX_ACCESSES 7     /* OW_ACCESS: transactions per frame (MAX_ARGS less the bus) */
#define MAX_ACCESS_WRITE 16 /* ... bytes each writes */
#define MAX_ACCESS_READ 8   /* ... bytes each reads */

static uint8_t buses;                  /* masters found at start-up */
static uint8_t first_reset[MAX_BUSES]; /* the master is not configured yet */
static uint8_t need_reset[MAX_BUSES];  /* a power phase happened since its last reset */

void device_all_off(void)
{
    motor_off();
    if (power_is_on()) {
        for (uint8_t j = 0; j < MAX_BUSES; j++) need_reset[j] = 1;
    }
    power_off();
}

void commands_init(uint8_t bus_count)
{
    buses = bus_count;
    for (uint8_t j = 0; j < MAX_BUSES; j++) {
        first_reset[j] = 1;
        need_reset[j] = 0;
    }
}

/* -- arguments ----------------------------------------------------------------------- */
static err_t bad(reply_t *reply, const char *detail)
{
    reply_add(reply, detail);
    return E_BAD_COMMAND;
}

/* A whole number in [low, high] (low >= 0: a negative one is out of range). */
static err_t whole(uint8_t argc, char **argv, uint8_t index, uint32_t low, uint32_t high,
                   uint32_t *out, reply_t *reply)
{
    char *end;
    const char *text = index < argc ? argv[index] : "";
    uint8_t negative = text[0] == '-';
    if (negative) text++;
    if (!text[0] || text[0] < '0' || text[0] > '9') {
        reply_addf(reply, "argument %u must be a whole number", index + 1);
        return E_BAD_COMMAND;
    }
    uint32_t value = strtoul(text, &end, 10);
    if (*end) {
        reply_addf(reply, "argument %u must be a whole number", index + 1);
        return E_BAD_COMMAND;
    }
    if ((negative && value) || value < low || value > high) {
        reply_addf(reply, "argument %u out of range", index + 1);
        return E_BAD_COMMAND;
    }
    *out = value;
    return E_OK;
}

/* A decimal number (digits, optional fraction) in thousandths, within [low, high]
 * (low >= 0: a negative one is out of range). */
static err_t decimal(uint8_t argc, char **argv, uint8_t index, uint32_t low, uint32_t high,
                     uint32_t *out, reply_t *reply)
{
    uint32_t value = 0, scale = 1000;
    uint8_t digits = 0, point = 0;
    const char *p = index < argc ? argv[index] : "";
    uint8_t negative = *p == '-';
    for (p += negative; *p; p++) {
        if (*p == '.' && !point) {
            point = 1;
        } else if (*p >= '0' && *p <= '9') {
            digits++;
            if (!point) {
                if (value > 4000000000UL / 10) goto range;
                value = value * 10 + (uint32_t)(*p - '0') * 1000;
                if (value > 4000000000UL) goto range;
            } else if (scale > 1) {
                scale /= 10;
                value += (uint32_t)(*p - '0') * scale;
            }
        } else {
            digits = 0;
            break;
        }
    }
    if (!digits) {
        reply_addf(reply, "argument %u must be a number", index + 1);
        return E_BAD_COMMAND;
    }
    if ((negative && value) || value < low || value > high) {
    range:
        reply_addf(reply, "argument %u out of range", index + 1);
        return E_BAD_COMMAND;
    }
    *out = value;
    return E_OK;
}

static int8_t nibble(char c)
{
    if (c >= '0' && c <= '9') return (int8_t)(c - '0');
    if (c >= 'A' && c <= 'F') return (int8_t)(c - 'A' + 10);
    if (c >= 'a' && c <= 'f') return (int8_t)(c - 'a' + 10);
    return -1;
}

/* Hex text to bytes; the byte count, or -1 when it is not whole bytes of hex. */
static int16_t unhex(const char *text, uint8_t *out, uint8_t room)
{
    uint8_t n = 0;
    while (text[0]) {
        int8_t high = nibble(text[0]);
        int8_t low = text[1] ? nibble(text[1]) : -1;
        if (high < 0 || low < 0 || n >= room) return -1;
        out[n++] = (uint8_t)(high << 4 | low);
        text += 2;
    }
    return n;
}

static void add_hex(reply_t *reply, const uint8_t *data, uint8_t count)
{
    static const char HEX[] = "0123456789ABCDEF";
    char text[2 * MAX_OW_BYTES + 1];
    for (uint8_t i = 0; i < count; i++) {
        text[2 * i] = HEX[data[i] >> 4];
        text[2 * i + 1] = HEX[data[i] & 15];
    }
    text[2 * count] = 0;
    reply_add(reply, text);
}

static err_t one_wire_bus(uint8_t argc, char **argv, uint8_t *bus, reply_t *reply)
{
    char *end;
    if (argc < 1 || !argv[0][0] || argv[0][0] == '-') return bad(reply, "a bus number comes first");
    unsigned long index = strtoul(argv[0], &end, 10);
    if (*end) return bad(reply, "a bus number comes first");
    if (index >= buses) {
        reply_addf(reply, "bus=%lu", index);
        return E_NO_BUS;
    }
    if (power_is_on()) {
        reply_add(reply, "bus carries power");
        return E_BUS_MODE;
    }
    *bus = (uint8_t)index;
    return E_OK;
}

static err_t synced_bus(uint8_t argc, char **argv, uint8_t *bus, reply_t *reply)
{
    err_t e = one_wire_bus(argc, argv, bus, reply);
    if (e == E_OK && need_reset[*bus]) {
        reply_addf(reply, "bus=%u", *bus);
        return E_NEED_RESET;
    }
    return e;
}

static err_t master_error(err_t e, uint8_t bus, reply_t *reply)
{
    if (e == E_NO_BUS) reply_addf(reply, "bus=%u master does not answer", bus);
    return e;
}

/* -- commands ------------------------------------------------------------------------ */
static err_t cmd_hello(uint8_t argc, char **argv, reply_t *reply)
{
    (void)argc, (void)argv;
    /* kept short: the handshake must get through a noisy line too */
    reply_add(reply, "id=" FIRMWARE_ID);
    reply_addf(reply, "v=%u", PROTOCOL_VERSION);
    reply_addf(reply, "buses=%u", buses);
    reply_addf(reply, "pmax=%lu", (unsigned long)PMAX_MS);
    reply_addf(reply, "quiet=%lu", (unsigned long)HOST_QUIET_MS);
    reply_add(reply, "fw=" FIRMWARE_VERSION);
    reply_add(reply, "ext=access");
    return E_OK;
}

static const char *const MOTOR_NAMES[] = {"off", "fold", "release"};

static err_t cmd_status(uint8_t argc, char **argv, reply_t *reply)
{
    (void)argc, (void)argv;
    reply_addf(reply, "t=%lu", (unsigned long)clock_ms());
    reply_add(reply, power_is_on() ? "bus=power" : "bus=data");
    reply_addf(reply, "motor=%s", MOTOR_NAMES[motor_mode()]);
    reply_addf(reply, "enc=%ld", (long)encoder_count());
    return E_OK;
}

/* A reset pulse with OW_RESET's rules: the master's first initialisation, the
 * re-synchronisation of every master after a power phase, a plain pulse otherwise. */
static err_t bus_reset(uint8_t bus, uint8_t *presence, reply_t *reply)
{
    err_t e = E_OK;
    uint32_t start = clock_ms();
    if (first_reset[bus]) {
        e = ow_configure(bus); /* the master's first initialisation */
        if (e != E_OK) return master_error(e, bus, reply);
        uint32_t spent = clock_ms() - start;
        if (spent < T_FIRST_INIT_MS) e = link_wait_ms(T_FIRST_INIT_MS - spent);
    } else if (need_reset[bus]) {
        /* after a power phase every bus settles and re-synchronises at once */
        e = link_wait_ms(T_SETUP_MS);
        for (uint8_t j = 0; j < MAX_BUSES; j++) need_reset[j] = 0;
    }
    if (e != E_OK) return e;
    first_reset[bus] = 0;
    need_reset[bus] = 0;
    e = ow_reset(bus, presence);
    return e != E_OK ? master_error(e, bus, reply) : E_OK;
}

static err_t cmd_ow_reset(uint8_t argc, char **argv, reply_t *reply)
{
    uint8_t bus, presence = 0;
    err_t e = one_wire_bus(argc, argv, &bus, reply);
    if (e == E_OK) e = bus_reset(bus, &presence, reply);
    if (e != E_OK) return e;
    reply_add(reply, presence ? "1" : "0");
    return E_OK;
}

/* One access of OW_ACCESS, "HEX:COUNT": its bytes and read count, or -1. */
static int8_t access_of(char *token, uint8_t *data, uint8_t *count)
{
    char *colon = strchr(token, ':');
    if (!colon || !colon[1] || colon[2]) return -1; /* one digit: 0..8 */
    if (colon[1] < '0' || colon[1] > '0' + MAX_ACCESS_READ) return -1;
    *count = (uint8_t)(colon[1] - '0');
    *colon = 0;
    int16_t n = unhex(token, data, MAX_ACCESS_WRITE);
    *colon = ':';
    return n < 0 ? -1 : (int8_t)n;
}

/* OW_ACCESS BUS HEX:R...: per access a reset pulse, HEX written, R bytes read; answered
 * "P:HEX" each. Every access is checked before anything reaches the bus. */
static err_t cmd_ow_access(uint8_t argc, char **argv, reply_t *reply)
{
    uint8_t bus, data[MAX_ACCESS_WRITE], count, presence, read[MAX_ACCESS_READ];
    static const char HEX[] = "0123456789ABCDEF";
    err_t e = one_wire_bus(argc, argv, &bus, reply);
    if (e != E_OK) return e;
    if (argc < 2 || argc - 1 > MAX_ACCESSES) {
        reply_addf(reply, "1..%u accesses", MAX_ACCESSES);
        return E_BAD_COMMAND;
    }
    for (uint8_t i = 1; i < argc; i++) {
        if (access_of(argv[i], data, &count) < 0) {
            return bad(reply, "an access is HEX:COUNT (0..16 bytes written, 0..8 read)");
        }
    }
    for (uint8_t i = 1; i < argc; i++) {
        int8_t n = access_of(argv[i], data, &count);
        e = bus_reset(bus, &presence, reply);
        for (int8_t j = 0; e == E_OK && j < n; j++) e = ow_write_byte(bus, data[j]);
        for (uint8_t j = 0; e == E_OK && j < count; j++) e = ow_read_byte(bus, &read[j]);
        if (e != E_OK) {
            /* the error alone: neither the earlier accesses' answers nor bus_reset's own
             * detail, which master_error gives once */
            reply->length = 0;
            return master_error(e, bus, reply);
        }
        char text[2 + 2 * MAX_ACCESS_READ + 1];
        text[0] = presence ? '1' : '0';
        text[1] = ':';
        for (uint8_t j = 0; j < count; j++) {
            text[2 + 2 * j] = HEX[read[j] >> 4];
            text[3 + 2 * j] = HEX[read[j] & 15];
        }
        text[2 + 2 * count] = 0;
        reply_add(reply, text);
    }
    return E_OK;
}

static err_t cmd_ow_write(uint8_t argc, char **argv, reply_t *reply)
{
    uint8_t bus, data[MAX_OW_BYTES];
    err_t e = synced_bus(argc, argv, &bus, reply);
    if (e != E_OK) return e;
    if (argc < 2) return bad(reply, "bytes must be hex");
    int16_t count = unhex(argv[1], data, sizeof data);
    if (count < 0 && strlen(argv[1]) > 2 * MAX_OW_BYTES) count = 0;
    if (count < 0) return bad(reply, "bytes must be hex");
    if (count < 1) return bad(reply, "1..32 bytes");
    for (int16_t i = 0; i < count; i++) {
        e = ow_write_byte(bus, data[i]);
        if (e != E_OK) return master_error(e, bus, reply);
    }
    return E_OK;
}

static err_t cmd_ow_read(uint8_t argc, char **argv, reply_t *reply)
{
    uint8_t bus, data[MAX_OW_BYTES];
    uint32_t count;
    err_t e = synced_bus(argc, argv, &bus, reply);
    if (e == E_OK) e = whole(argc, argv, 1, 1, MAX_OW_BYTES, &count, reply);
    if (e != E_OK) return e;
    for (uint8_t i = 0; i < count; i++) {
        e = ow_read_byte(bus, &data[i]);
        if (e != E_OK) return master_error(e, bus, reply);
    }
    add_hex(reply, data, (uint8_t)count);
    return E_OK;
}

static err_t cmd_ow_triplet(uint8_t argc, char **argv, reply_t *reply)
{
    uint8_t bus, id, cmp, taken;
    uint32_t direction;
    err_t e = synced_bus(argc, argv, &bus, reply);
    if (e == E_OK) e = whole(argc, argv, 1, 0, 1, &direction, reply);
    if (e != E_OK) return e;
    e = ow_triplet(bus, (uint8_t)direction, &id, &cmp, &taken);
    if (e != E_OK) return master_error(e, bus, reply);
    reply_addf(reply, "%u", id);
    reply_addf(reply, "%u", cmp);
    reply_addf(reply, "%u", taken);
    return E_OK;
}

static err_t cmd_ow_triplets(uint8_t argc, char **argv, reply_t *reply)
{
    uint8_t bus, directions[MAX_OW_BYTES] = {0};
    uint8_t results[3][MAX_TRIPLETS / 8] = {{0}};
    uint32_t count;
    err_t e = synced_bus(argc, argv, &bus, reply);
    if (e == E_OK) e = whole(argc, argv, 1, 1, MAX_TRIPLETS, &count, reply);
    if (e != E_OK) return e;
    if (argc < 3 || unhex(argv[2], directions, sizeof directions) < 0) {
        return bad(reply, "directions must be hex");
    }
    for (uint8_t i = 0; i < count; i++) {
        uint8_t bit[3];
        e = ow_triplet(bus, directions[i / 8] >> (i % 8) & 1, &bit[0], &bit[1], &bit[2]);
        if (e != E_OK) return master_error(e, bus, reply);
        for (uint8_t k = 0; k < 3; k++) results[k][i / 8] |= (uint8_t)(bit[k] << (i % 8));
    }
    for (uint8_t k = 0; k < 3; k++) add_hex(reply, results[k], (uint8_t)((count + 7) / 8));
    return E_OK;
}

static err_t cmd_bus(uint8_t argc, char **argv, reply_t *reply)
{
    uint8_t powered[MAX_BUSES];
    uint32_t limit;
    if (argc >= 1 && strcmp(argv[0], "DATA") == 0) {
        device_all_off();
        return E_OK;
    }
    if (argc != 3 || strcmp(argv[0], "POWER") != 0) {
        return bad(reply, "BUS DATA or BUS POWER POLS MAX_MS");
    }
    if (strlen(argv[1]) != buses) {
        reply_addf(reply, "one of P or - per bus (%u)", buses);
        return E_BAD_COMMAND;
    }
    for (uint8_t j = 0; j < buses; j++) {
        char c = argv[1][j]; /* one polarity always: powered (P) or left in data mode (-) */
        if (c != 'P' && c != '-') return bad(reply, "each bus is P (power) or - (data)");
        powered[j] = c == 'P';
    }
    err_t e = decimal(argc, argv, 2, 0, 4000000000UL, &limit, reply);
    if (e != E_OK) return e;
    if (limit > PMAX_MS * 1000UL) {
        reply_addf(reply, "max_ms=%lu", (unsigned long)PMAX_MS);
        return E_POWER_LIMIT;
    }
    power_on(powered, buses, limit / 1000UL);
    return E_OK;
}

static err_t cmd_current(uint8_t argc, char **argv, reply_t *reply)
{
    (void)argc, (void)argv;
    uint32_t sum[MAX_BUSES] = {0};
    uint16_t samples = 0;
    uint32_t start = clock_ms();
    do { /* a CURRENT_SAMPLE_MS mean of every shunt */
        for (uint8_t j = 0; j < buses; j++) sum[j] += current_ma(j);
        samples++;
        err_t e = link_poll();
        if (e != E_OK) return e;
    } while (clock_ms() - start < CURRENT_SAMPLE_MS);
    for (uint8_t j = 0; j < buses; j++) reply_addf(reply, "%lu", (unsigned long)(sum[j] / samples));
    return E_OK;
}

static err_t cmd_wait(uint8_t argc, char **argv, reply_t *reply)
{
    uint32_t ms;
    err_t e = decimal(argc, argv, 0, 0, MAX_WAIT_MS * 1000UL, &ms, reply);
    return e != E_OK ? e : link_wait_ms((ms + 500) / 1000);
}

static err_t motor_fold(uint32_t target, uint32_t timeout, uint32_t duty, reply_t *reply)
{
    uint32_t start = clock_ms(), moved = start;
    int32_t last = encoder_count();
    err_t e = E_OK;
    motor_run(MOTOR_FOLD, duty);
    while (encoder_count() < (int32_t)target) {
        uint32_t now = clock_ms();
        if (now - start >= timeout) {
            e = E_TIMEOUT;
            break;
        }
        if (now - moved >= STALL_MS) {
            e = E_STALL;
            break;
        }
        e = link_poll();
        if (e != E_OK) break;
        set_sleep_mode(SLEEP_MODE_IDLE);
        sleep_mode(); /* an encoder edge or the 1 ms tick wakes it */
        int32_t count = encoder_count();
        if (count != last) {
            last = count;
            moved = now;
        }
    }
    motor_off();
    if (e == E_OK || e == E_TIMEOUT || e == E_STALL) {
        reply_addf(reply, "enc=%ld", (long)encoder_count());
    }
    return e;
}

static err_t motor_release(uint32_t timeout, reply_t *reply)
{
    uint32_t start = clock_ms();
    err_t e = E_OK;
    motor_run(MOTOR_RELEASE, 100000UL);
    while (!endstop_closed()) {
        if (clock_ms() - start >= timeout) {
            e = E_TIMEOUT;
            break;
        }
        e = link_poll();
        if (e != E_OK) break;
        set_sleep_mode(SLEEP_MODE_IDLE);
        sleep_mode();
    }
    motor_off();
    if (e == E_OK) {
        encoder_zero(); /* at the end stop every thread is out */
        reply_add(reply, "enc=0");
    } else if (e == E_TIMEOUT) {
        reply_addf(reply, "enc=%ld", (long)encoder_count());
    }
    return e;
}

static err_t cmd_motor(uint8_t argc, char **argv, reply_t *reply)
{
    uint32_t target, timeout, duty;
    err_t e;
    if (argc == 4 && strcmp(argv[0], "FOLD") == 0) {
        e = whole(argc, argv, 1, 0, 1000000000UL, &target, reply);
        if (e == E_OK) e = decimal(argc, argv, 2, 1000, MAX_WAIT_MS * 1000UL, &timeout, reply);
        if (e == E_OK) e = decimal(argc, argv, 3, 10, 100000, &duty, reply);
        return e != E_OK ? e : motor_fold(target, timeout / 1000, duty, reply);
    }
    if (argc == 2 && strcmp(argv[0], "RELEASE") == 0) {
        e = decimal(argc, argv, 1, 1000, MAX_WAIT_MS * 1000UL, &timeout, reply);
        return e != E_OK ? e : motor_release(timeout / 1000, reply);
    }
    return bad(reply, "MOTOR FOLD TARGET TIMEOUT_MS DUTY | RELEASE TIMEOUT_MS");
}

static err_t cmd_encoder(uint8_t argc, char **argv, reply_t *reply)
{
    (void)argc, (void)argv;
    reply_addf(reply, "%ld", (long)encoder_count());
    return E_OK;
}

static err_t cmd_stop(uint8_t argc, char **argv, reply_t *reply)
{
    (void)argc, (void)argv, (void)reply;
    device_all_off();
    return E_OK;
}

/* The command table: name -> handler. */
static const command_t COMMANDS[] = {
    {"HELLO", cmd_hello},
    {"STATUS", cmd_status},
    {"OW_RESET", cmd_ow_reset},
    {"OW_WRITE", cmd_ow_write},
    {"OW_READ", cmd_ow_read},
    {"OW_TRIPLET", cmd_ow_triplet},
    {"OW_TRIPLETS", cmd_ow_triplets},
    {"OW_ACCESS", cmd_ow_access},
    {"BUS", cmd_bus},
    {"CURRENT", cmd_current},
    {"WAIT", cmd_wait},
    {"MOTOR", cmd_motor},
    {"ENCODER", cmd_encoder},
    {"STOP", cmd_stop},
};

handler_t command_find(const char *name)
{
    for (uint8_t i = 0; i < sizeof COMMANDS / sizeof COMMANDS[0]; i++) {
        if (strcmp(COMMANDS[i].name, name) == 0) return COMMANDS[i].run;
    }
    return 0;
}
