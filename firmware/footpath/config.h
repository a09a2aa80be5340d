// Footpath board configuration: pins, rates, addresses. Everything the firmware can be set to is here.
#pragma once

#define FIRMWARE_MAJOR 0
#define FIRMWARE_MINOR 1
#define FIRMWARE_PATCH 0
#define BOARD_ID 1UL

// Serial: 250,000 baud is exact at 16 MHz (UBRR = 7 with U2X); 115,200 would be 2.1 % off (docs/PROTOCOL.md).
#define SERIAL_BAUD 250000UL

// IMU sample rate, Hz. Timer1 runs at F_CPU / 8 = 2 MHz, so 200 Hz is exactly 10,000 ticks.
#define IMU_RATE_HZ 200
// Ultrasound cycles per second (one transmitter per cycle, front and back alternating).
#define US_RATE_HZ 40
// Longest time of flight waited for, µs (HC-SR04 range ~4 m one way is ~12 ms).
#define US_TIMEOUT_US 15000UL
// Fixed delay between the IR sync and the transmitter's burst leaving (measured per board), µs.
#define US_SYNC_OFFSET_US 0

// I2C at 400 kHz. IMU 1 at the primary addresses, IMU 2 at the alternate ones (ADXL345 SDO high, ITG-3200 AD0 high).
#define I2C_HZ 400000UL
#define ADXL345_ADDR_1 0x53
#define ITG3200_ADDR_1 0x68
#define ADXL345_ADDR_2 0x1D
#define ITG3200_ADDR_2 0x69
#define IMU_COUNT 2

// Sensor scales announced in the hello (datasheet values).
#define ACCEL_UG_PER_COUNT 3906      // ADXL345 full resolution
#define ACCEL_RANGE_G 16
#define GYRO_COUNTS_PER_DPS_X1000 14375UL  // ITG-3200
#define GYRO_RANGE_DPS 2000
// Proximity (Sharp GP2Y0A-style): range_mm = K / (counts - OFFSET).
#define PROXIMITY_K_MM_COUNTS 30000UL
#define PROXIMITY_OFFSET_COUNTS 20

// Pins. Proximity: toe on ADC0 (A0), heel on ADC1 (A1).
#define PROX_TOE_ADC 0
#define PROX_HEEL_ADC 1
// HC-SR04 receivers: trigger shared on PD2; IR sync LED on PD3.
#define US_TRIG_DDR DDRD
#define US_TRIG_PORT PORTD
#define US_TRIG_BIT 2
#define IR_SYNC_DDR DDRD
#define IR_SYNC_PORT PORTD
#define IR_SYNC_BIT 3
// Ten echo inputs, with pin-change interrupts: PD4-PD7 (receivers 0-3, forward), PB0-PB5 (receivers 4-9;
// 4 forward, 5-9 backward).
#define US_RECEIVERS 10

// How often the board repeats its hello and status, ms.
#define HELLO_PERIOD_MS 2000
#define STATUS_PERIOD_MS 1000
