// Footpath board firmware for the ATmega328P (16 MHz): two ADXL345 + ITG-3200 IMUs over I2C, toe and heel
// proximity on the ADC, ten HC-SR04 receivers timed by pin-change interrupts with an IR sync, and the binary
// protocol of docs/PROTOCOL.md (COBS frames, CRC-16/CCITT-FALSE) at 250,000 baud.
//
// Timing: Timer1 runs free at 2 MHz. Its overflow extends it to a 32-bit µs clock, and its compare B fires
// every 5 ms (200 Hz) to time-stamp a sample. The main loop reads the sensors for each time-stamp and queues the
// frame; the UART sends from a ring buffer by interrupt. Ultrasound never blocks: echoes are timed in the
// pin-change interrupts and sent when the cycle ends. If the link cannot keep up, whole frames are dropped and
// counted (status message), never half-sent.
//
// Build with `make -C firmware` (avr-gcc, no Arduino core needed); `-DFOOTPATH_SYNTHETIC` sends a deterministic
// walk with no sensors attached.
#include <avr/interrupt.h>
#include <avr/io.h>
#include <stdint.h>
#include <string.h>

#include "config.h"

#define TICKS_PER_SAMPLE (2000000UL / IMU_RATE_HZ)

// ---------------------------------------------------------------- clock
static volatile uint32_t t1_overflows;
ISR(TIMER1_OVF_vect) { t1_overflows++; }

// µs since reset, wrapping at 2^32 (every 71.6 min). Each overflow is 65,536 ticks = 32,768 µs.
static uint32_t micros32(void) {
  uint8_t sreg = SREG;
  cli();
  uint16_t lo = TCNT1;
  uint32_t hi = t1_overflows;
  if ((TIFR1 & _BV(TOV1)) && lo < 0x8000) hi++;
  SREG = sreg;
  return hi * 32768UL + (lo >> 1);
}

// Sample time-stamps queued by the compare interrupt, taken by the main loop.
#define STAMP_QUEUE 4
static volatile uint32_t stamps[STAMP_QUEUE];
static volatile uint8_t stamp_head, stamp_tail;
static volatile uint16_t stamps_lost;
ISR(TIMER1_COMPB_vect) {
  OCR1B += (uint16_t)TICKS_PER_SAMPLE;
  uint8_t next = (stamp_head + 1) % STAMP_QUEUE;
  if (next == stamp_tail) {
    stamps_lost++;
    return;
  }
  stamps[stamp_head] = micros32();
  stamp_head = next;
}

// ---------------------------------------------------------------- UART, interrupt-driven transmit
#define TX_SIZE 256
static volatile uint8_t tx_buf[TX_SIZE];
static volatile uint8_t tx_head, tx_tail;
ISR(USART_UDRE_vect) {
  if (tx_head == tx_tail) {
    UCSR0B &= ~_BV(UDRIE0);
    return;
  }
  UDR0 = tx_buf[tx_tail];
  tx_tail = (uint8_t)(tx_tail + 1);
}

static uint8_t tx_free(void) {
  uint8_t sreg = SREG;
  cli();
  uint8_t used = (uint8_t)(tx_head - tx_tail);
  SREG = sreg;
  return (uint8_t)(TX_SIZE - 1 - used);
}

static void uart_init(void) {
  UCSR0A = _BV(U2X0);
  uint16_t ubrr = (uint16_t)(F_CPU / (8UL * SERIAL_BAUD) - 1);
  UBRR0H = (uint8_t)(ubrr >> 8);
  UBRR0L = (uint8_t)ubrr;
  UCSR0B = _BV(TXEN0);
  UCSR0C = _BV(UCSZ01) | _BV(UCSZ00);  // 8N1
}

// ---------------------------------------------------------------- protocol: CRC-16/CCITT-FALSE, COBS
static uint16_t crc16(const uint8_t *p, uint8_t n) {
  uint16_t crc = 0xFFFF;
  while (n--) {
    crc ^= (uint16_t)(*p++) << 8;
    for (uint8_t i = 0; i < 8; i++) crc = (crc & 0x8000) ? (uint16_t)((crc << 1) ^ 0x1021) : (uint16_t)(crc << 1);
  }
  return crc;
}

static uint16_t dropped_frames;

// COBS-encode body (with its CRC appended) into the ring buffer, then the 0x00 delimiter. The frame goes whole
// or not at all.
static void send_frame(uint8_t *body, uint8_t n) {
  uint16_t crc = crc16(body, n);
  body[n++] = (uint8_t)crc;
  body[n++] = (uint8_t)(crc >> 8);
  if (tx_free() < (uint8_t)(n + 2)) {
    dropped_frames++;
    return;
  }
  uint8_t head = tx_head;
  uint8_t code_at = head++;
  uint8_t code = 1;
  for (uint8_t i = 0; i < n; i++) {
    if (body[i] == 0) {
      tx_buf[code_at] = code;
      code_at = head++;
      code = 1;
    } else {
      tx_buf[head++] = body[i];
      code++;
    }
  }
  tx_buf[code_at] = code;
  tx_buf[head++] = 0;
  uint8_t sreg = SREG;
  cli();
  tx_head = head;
  UCSR0B |= _BV(UDRIE0);
  SREG = sreg;
}

static uint8_t *put16(uint8_t *p, uint16_t v) {
  p[0] = (uint8_t)v;
  p[1] = (uint8_t)(v >> 8);
  return p + 2;
}
static uint8_t *put32(uint8_t *p, uint32_t v) {
  p = put16(p, (uint16_t)v);
  return put16(p, (uint16_t)(v >> 16));
}

static uint8_t frame[64];

static void send_hello(void) {
  uint8_t *p = frame;
  *p++ = 0x01;
  *p++ = 1;  // protocol version
  *p++ = FIRMWARE_MAJOR;
  *p++ = FIRMWARE_MINOR;
  *p++ = FIRMWARE_PATCH;
  p = put32(p, BOARD_ID);
  p = put16(p, IMU_RATE_HZ);
  p = put16(p, US_RATE_HZ);
  *p++ = IMU_COUNT;
  *p++ = US_RECEIVERS;
  p = put16(p, ACCEL_UG_PER_COUNT);
  *p++ = ACCEL_RANGE_G;
  p = put32(p, GYRO_COUNTS_PER_DPS_X1000);
  p = put16(p, GYRO_RANGE_DPS);
  p = put32(p, PROXIMITY_K_MM_COUNTS);
  p = put16(p, PROXIMITY_OFFSET_COUNTS);
  send_frame(frame, (uint8_t)(p - frame));
}

static uint16_t i2c_errors;
static uint8_t status_flags;

static void send_status(uint32_t now) {
  uint8_t *p = frame;
  *p++ = 0x04;
  p = put32(p, now);
  p = put16(p, (uint16_t)(dropped_frames + stamps_lost));
  p = put16(p, i2c_errors);
  *p++ = status_flags;
  send_frame(frame, (uint8_t)(p - frame));
}

// ---------------------------------------------------------------- sensors
static int16_t imu[IMU_COUNT][6];
static uint16_t prox[2];

#ifndef FOOTPATH_SYNTHETIC
// Blocking TWI with a bounded wait: a stuck bus costs one sample (counted), never the loop.
static uint8_t twi_wait(void) {
  for (uint16_t n = 0; n < 2000; n++)
    if (TWCR & _BV(TWINT)) return 1;
  i2c_errors++;
  return 0;
}
static uint8_t twi_start(uint8_t addr_rw) {
  TWCR = _BV(TWINT) | _BV(TWSTA) | _BV(TWEN);
  if (!twi_wait()) return 0;
  TWDR = addr_rw;
  TWCR = _BV(TWINT) | _BV(TWEN);
  return twi_wait();
}
static void twi_stop(void) { TWCR = _BV(TWINT) | _BV(TWSTO) | _BV(TWEN); }
static uint8_t twi_write_reg(uint8_t addr, uint8_t reg, uint8_t value) {
  uint8_t ok = twi_start((uint8_t)(addr << 1));
  if (ok) {
    TWDR = reg;
    TWCR = _BV(TWINT) | _BV(TWEN);
    ok = twi_wait();
  }
  if (ok) {
    TWDR = value;
    TWCR = _BV(TWINT) | _BV(TWEN);
    ok = twi_wait();
  }
  twi_stop();
  return ok;
}
static uint8_t twi_read(uint8_t addr, uint8_t reg, uint8_t *out, uint8_t n) {
  uint8_t ok = twi_start((uint8_t)(addr << 1));
  if (ok) {
    TWDR = reg;
    TWCR = _BV(TWINT) | _BV(TWEN);
    ok = twi_wait();
  }
  if (ok) ok = twi_start((uint8_t)((addr << 1) | 1));
  for (uint8_t i = 0; ok && i < n; i++) {
    TWCR = _BV(TWINT) | _BV(TWEN) | (i + 1 < n ? _BV(TWEA) : 0);
    ok = twi_wait();
    out[i] = TWDR;
  }
  twi_stop();
  return ok;
}

static const uint8_t accel_addr[2] = {ADXL345_ADDR_1, ADXL345_ADDR_2};
static const uint8_t gyro_addr[2] = {ITG3200_ADDR_1, ITG3200_ADDR_2};

static void sensors_init(void) {
  TWSR = 0;
  TWBR = (uint8_t)((F_CPU / I2C_HZ - 16) / 2);
  for (uint8_t k = 0; k < IMU_COUNT; k++) {
    uint8_t ok = twi_write_reg(accel_addr[k], 0x31, 0x0B)   // DATA_FORMAT: full resolution, ±16 g
                 && twi_write_reg(accel_addr[k], 0x2C, 0x0C)  // BW_RATE: 400 Hz output
                 && twi_write_reg(accel_addr[k], 0x2D, 0x08)  // POWER_CTL: measure
                 && twi_write_reg(gyro_addr[k], 0x3E, 0x01)   // PWR_MGM: PLL on the X gyro
                 && twi_write_reg(gyro_addr[k], 0x15, 0x00)   // SMPLRT_DIV: 1 kHz
                 && twi_write_reg(gyro_addr[k], 0x16, 0x1B);  // DLPF_FS: ±2000 °/s, 42 Hz
    if (!ok) status_flags |= (uint8_t)(1 << k);
  }
  ADMUX = _BV(REFS0);  // AVcc reference
  ADCSRA = _BV(ADEN) | _BV(ADPS2) | _BV(ADPS1) | _BV(ADPS0);
}

static uint16_t adc_read(uint8_t channel) {
  ADMUX = (uint8_t)(_BV(REFS0) | (channel & 7));
  ADCSRA |= _BV(ADSC);
  while (ADCSRA & _BV(ADSC)) {
  }
  return ADC;
}

static void sensors_read(uint16_t seq) {
  (void)seq;
  uint8_t b[6];
  for (uint8_t k = 0; k < IMU_COUNT; k++) {
    if (twi_read(accel_addr[k], 0x32, b, 6))  // DATAX0..DATAZ1, little-endian
      for (uint8_t i = 0; i < 3; i++) imu[k][i] = (int16_t)(b[2 * i] | (b[2 * i + 1] << 8));
    if (twi_read(gyro_addr[k], 0x1D, b, 6))  // GYRO_XOUT_H..GYRO_ZOUT_L, big-endian
      for (uint8_t i = 0; i < 3; i++) imu[k][3 + i] = (int16_t)((b[2 * i] << 8) | b[2 * i + 1]);
  }
  prox[0] = adc_read(PROX_TOE_ADC);
  prox[1] = adc_read(PROX_HEEL_ADC);
}
#else
// Synthetic walk: one stride a second. Stance (60 %) sees gravity alone; swing swings the foot forward with a
// half-sine of acceleration and pitch rate. Deterministic: the same counts on every run.
static int16_t half_sine(uint16_t k, uint16_t n, int16_t amplitude) {
  // A 16-entry quarter-wave table, interpolated: no floating point on the AVR.
  static const uint8_t quarter[17] = {0, 25, 50, 74, 98, 120, 142, 162, 180, 197, 212, 225, 236, 244, 250, 254, 255};
  uint16_t x = (uint16_t)((uint32_t)k * 32 / n);  // 0..31 over the half period
  uint8_t v = x < 16 ? quarter[x] : quarter[32 - x];
  return (int16_t)((int32_t)amplitude * v / 255);
}
static void sensors_init(void) { status_flags |= 4; }
static void sensors_read(uint16_t seq) {
  uint16_t phase = seq % IMU_RATE_HZ, stance = IMU_RATE_HZ * 6 / 10;
  for (uint8_t k = 0; k < IMU_COUNT; k++) {
    int16_t ax = 0, az = 256, gy = 0;  // 256 counts = 1 g at 3.906 mg
    if (phase >= stance) {
      uint16_t s = phase - stance, n = IMU_RATE_HZ - stance;
      ax = half_sine(s, n, 300);
      gy = half_sine(s, n, 4312);  // 300 °/s at 14.375 counts per °/s
      az = (int16_t)(256 + half_sine(s, n, 120));
    }
    imu[k][0] = ax;
    imu[k][1] = (int16_t)(k ? 2 : -2);
    imu[k][2] = az;
    imu[k][3] = 0;
    imu[k][4] = gy;
    imu[k][5] = 0;
  }
  prox[0] = phase < stance ? 300 : 120;
  prox[1] = phase < stance / 2 ? 300 : 100;
}
#endif

static void send_sample(uint32_t t, uint16_t seq) {
  uint8_t *p = frame;
  *p++ = 0x02;
  p = put32(p, t);
  p = put16(p, seq);
  for (uint8_t k = 0; k < IMU_COUNT; k++)
    for (uint8_t i = 0; i < 6; i++) p = put16(p, (uint16_t)imu[k][i]);
  p = put16(p, prox[0]);
  p = put16(p, prox[1]);
  send_frame(frame, (uint8_t)(p - frame));
}

// ---------------------------------------------------------------- ultrasound
static volatile uint32_t echo_rise[US_RECEIVERS], echo_fall[US_RECEIVERS];
static volatile uint8_t last_pind, last_pinb;

#ifndef FOOTPATH_SYNTHETIC
static void echo_edges(uint8_t first, uint8_t now, uint8_t before, uint8_t shift, uint8_t count) {
  uint8_t changed = (uint8_t)((now ^ before) >> shift);
  if (!changed) return;
  uint32_t t = micros32();
  for (uint8_t i = 0; i < count; i++) {
    if (!(changed & (1 << i))) continue;
    if ((now >> (shift + i)) & 1) echo_rise[first + i] = t;
    else if (!echo_fall[first + i]) echo_fall[first + i] = t;
  }
}
ISR(PCINT2_vect) {  // PD4-PD7: receivers 0-3
  uint8_t now = PIND;
  echo_edges(0, now, last_pind, 4, 4);
  last_pind = now;
}
ISR(PCINT0_vect) {  // PB0-PB5: receivers 4-9
  uint8_t now = PINB;
  echo_edges(4, now, last_pinb, 0, 6);
  last_pinb = now;
}
#endif

static uint32_t us_start;
static uint16_t us_seq;
static uint8_t us_transmitter, us_active, ir_on;

static void us_init(void) {
  US_TRIG_DDR |= _BV(US_TRIG_BIT);
  IR_SYNC_DDR |= _BV(IR_SYNC_BIT);
#ifndef FOOTPATH_SYNTHETIC
  PCMSK2 = 0xF0;  // PD4-PD7
  PCMSK0 = 0x3F;  // PB0-PB5
  PCICR = _BV(PCIE2) | _BV(PCIE0);
  last_pind = PIND;
  last_pinb = PINB;
#endif
}

// Start a cycle: arm the receivers (10 µs trigger) and flash the IR sync; 1 ms of IR means "front transmitter",
// 2 ms "back". The right foot fires the named transmitter on the sync's falling edge.
static void us_start_cycle(uint32_t now) {
  uint8_t sreg = SREG;
  cli();
  for (uint8_t i = 0; i < US_RECEIVERS; i++) echo_rise[i] = echo_fall[i] = 0;
  SREG = sreg;
  US_TRIG_PORT |= _BV(US_TRIG_BIT);
  uint32_t t0 = micros32();
  while (micros32() - t0 < 10) {
  }
  US_TRIG_PORT &= ~_BV(US_TRIG_BIT);
  IR_SYNC_PORT |= _BV(IR_SYNC_BIT);
  ir_on = 1;
  us_start = now;
  us_active = 1;
}

static void us_finish(void) {
  uint8_t *p = frame;
  *p++ = 0x03;
  p = put32(p, us_start);
  p = put16(p, us_seq++);
  *p++ = us_transmitter;
  *p++ = US_RECEIVERS;
  for (uint8_t i = 0; i < US_RECEIVERS; i++) {
    uint16_t tof = 0;
#ifndef FOOTPATH_SYNTHETIC
    uint8_t sreg = SREG;
    cli();
    uint32_t r = echo_rise[i], f = echo_fall[i];
    SREG = sreg;
    if (r && f > r && f - r < US_TIMEOUT_US) tof = (uint16_t)(f - r - US_SYNC_OFFSET_US);
#else
    // Synthetic: the forward receivers hear the front transmitter at 0.3-0.5 m, the backward ones the back.
    uint8_t facing = (i < US_RECEIVERS / 2) == (us_transmitter == 0);
    if (facing) tof = (uint16_t)(900 + 60 * i + (us_seq % 40) * 10);
#endif
    p = put16(p, tof);
  }
  send_frame(frame, (uint8_t)(p - frame));
  us_active = 0;
  us_transmitter ^= 1;
}

// ---------------------------------------------------------------- main
static uint16_t seq;
static uint32_t last_hello, last_status;

void setup(void) {
  cli();
  TCCR1A = 0;
  TCCR1B = _BV(CS11);  // F_CPU / 8 = 2 MHz
  OCR1B = (uint16_t)TICKS_PER_SAMPLE;
  TIMSK1 = _BV(TOIE1) | _BV(OCIE1B);
  uart_init();
  sensors_init();
  us_init();
  sei();
  send_hello();
  last_hello = last_status = micros32();
}

void loop(void) {
  while (stamp_tail != stamp_head) {
    uint32_t t = stamps[stamp_tail];
    stamp_tail = (uint8_t)((stamp_tail + 1) % STAMP_QUEUE);
    sensors_read(seq);
    send_sample(t, seq++);
  }
  uint32_t now = micros32();
  if (ir_on && now - us_start >= (us_transmitter ? 2000UL : 1000UL)) {
    IR_SYNC_PORT &= ~_BV(IR_SYNC_BIT);
    ir_on = 0;
  }
  if (us_active && now - us_start >= US_TIMEOUT_US) us_finish();
  if (!us_active && now - us_start >= 1000000UL / US_RATE_HZ) us_start_cycle(now);
  if (now - last_status >= STATUS_PERIOD_MS * 1000UL) {
    last_status = now;
    send_status(now);
  }
  if (now - last_hello >= HELLO_PERIOD_MS * 1000UL) {
    last_hello = now;
    send_hello();
  }
}

#ifndef ARDUINO
int main(void) {
  setup();
  for (;;) loop();
}
#endif
