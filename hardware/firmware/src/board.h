/* Pin map and electrical constants of the chainfold controller on an Arduino Mega 2560.
 *
 * docs/hardware.md ("The reference firmware") has the wiring table; this file is
 * the one place the firmware names pins and scale factors.
 */
#ifndef CHAINFOLD_BOARD_H
#define CHAINFOLD_BOARD_H

#include <avr/io.h>

#define FIRMWARE_ID "chainfold-mega2560"
#define FIRMWARE_VERSION "0.3.1"
#define PROTOCOL_VERSION 3

/* UART0 (USB): the host link, 8N1. */
#define HOST_BAUD 115200UL
/* The device's buses (one per chain): as many as the DS2482-800s have channels; the
 * commutator has two switch outputs per bus and the current sense a mux channel each. */
#define MAX_BUSES 24

/* 1-Wire masters: DS2482-800s on the TWI (SCL PD0 = D21, SDA PD1 = D20, 4.7 kohm
 * pull-ups to 5 V), 400 kHz. Chip i answers at DS2482_ADDRESS + i (AD2..AD0 = i);
 * bus j is chip j / 8, channel IO(j % 8). The busy flag is polled every
 * OW_POLL_US; a master busy for longer than OW_BUSY_MS does not answer. */
#define TWI_HZ 400000UL
#define DS2482_ADDRESS 0x18
#define DS2482_COUNT 3
#define DS2482_CHANNELS 8
#define OW_POLL_US 40
#define OW_BUSY_MS 5UL

/* Commutator: six daisy-chained 74HC595s, bit-banged on PORTA (docs/hardware.md
 * "Pin map and wiring"). The bus line keeps one polarity always (the paper's
 * commutator, "Force-Guiding Particle Chains for Shape-Shifting Displays", Lasagni &
 * Römer: it "decouples data line and power supply"); per bus j two outputs, each
 * through a gate driver (register k / 8, QA..QH = k % 8, register 0 next to the MCU):
 *   output 2j   (SR_POWER_OUT)   bus j's high-side power switch: 1 = the line on V_bus
 *                                (15..20 V, through the bus's current-sense shunt);
 *   output 2j+1 (SR_ISOLATE_OUT) bus j's data-line disconnect: 1 = the line cut off
 *                                from its DS2482-800 channel (whose IO pin takes 6 V).
 * Every output low = the line on its 1-Wire master and off V_bus = data mode. The
 * firmware switches break-before-make: on, the disconnect opens and only after
 * SR_DEAD_TIME_US the power switch closes; off, the power switch opens and after
 * SR_DEAD_TIME_US (the line falls below 5 V through its bleeder) the master is
 * reconnected. A 1 on the power output with a 0 on the disconnect is never latched.
 * Bits are shifted in from output 47 down to output 0 (SER, rising SRCLK) and appear
 * on a rising RCLK. /OE has a 10 kohm pull-up to 5 V and every output a 10 kohm
 * pull-down: while the MCU is in reset (its pins are inputs) or /OE is high, every
 * output is low = data mode, power off. There both outputs fall at once, so the
 * hardware keeps the order: the disconnect's gate driver has an RC delay that recloses
 * the data line only well after the power switch has opened. /SRCLR is tied to 5 V. */
#define SR_PORT PORTA
#define SR_DDR DDRA
#define SR_SER_BIT PA0   /* D22: SER of register 0 */
#define SR_SRCLK_BIT PA1 /* D23: SRCLK of all six */
#define SR_RCLK_BIT PA2  /* D24: RCLK of all six */
#define SR_OE_BIT PA3    /* D25: /OE of all six, pulled up */
#define SR_OUTPUTS (2 * MAX_BUSES)
#define SR_POWER_OUT(j) (2 * (j))
#define SR_ISOLATE_OUT(j) (2 * (j) + 1)
#define SR_DEAD_TIME_US 100

/* Current sense: bus j's shunt amplifier (0.1 ohm shunt, gain 20: 2 mV per mA) on
 * channel j % 16 of CD74HC4067 16:1 analog multiplexer j / 16; both muxes share the
 * select lines S0..S3 on PC0..PC3 (D37..D34), mux 0's common output on ADC0 (A0),
 * mux 1's (buses 16..23 on channels 0..7) on ADC1 (A1); /E of both tied to GND.
 * After a select change the reading waits MUX_SETTLE_US (the mux's switching time
 * and the ADC's sample capacitor through its on-resistance). AVCC = 5 V reference. */
#define MUX_PORT PORTC
#define MUX_DDR DDRC
#define MUX_SELECT_MASK 0x0F
#define MUX_CHANNELS 16
#define MUX_SETTLE_US 10
#define CURRENT_MV_PER_MA 2
#define ADC_REF_MV 5000UL

/* Motor driver: PWM on OC1A = PB5 (D11), direction on PB4 (D10): 1 winds (fold),
 * 0 unwinds (release). Timer1 fast PWM, TOP = ICR1 = 3999: 4 kHz at 16 MHz. */
#define MOTOR_PWM_TOP 3999U
#define MOTOR_DIR_BIT PB4
#define MOTOR_PWM_BIT PB5

/* Quadrature encoder A on PB0 (D53, PCINT0), B on PB1 (D52, PCINT1); the spool's
 * end-stop switch on PB2 (D51), closed (low) when every thread is out. All three
 * have external 4.7 kohm pull-ups to 5 V (open-collector encoder outputs). */
#define ENC_A_BIT PB0
#define ENC_B_BIT PB1
#define ENDSTOP_BIT PB2

/* Activity LED L on PB7 (D13): lit while a command runs. */
#define LED_BIT PB7

/* Device-side limits (docs/protocol.md). */
#define PMAX_MS 5000UL           /* longest power-on the device allows */
#define HOST_QUIET_MS 1000UL     /* no host byte this long: power and motor off */
#define KEEPALIVE_MS 50UL        /* BUSY while a command runs */
#define STALL_MS 100UL           /* encoder unmoved this long: stall */
#define MAX_WAIT_MS 600000UL
#define T_FIRST_INIT_MS 205UL    /* first reset after start-up: master initialisation */
#define T_SETUP_MS 78UL          /* first reset after a power phase: re-synchronisation */
#define CURRENT_SAMPLE_MS 2UL

#endif
