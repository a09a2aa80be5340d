// Run an ATmega328P firmware in simavr for a number of simulated seconds and write every byte its UART sends to
// a file: the firmware test decodes that capture with the Rust decoder.
// Usage: uart-capture firmware.elf seconds out.bin
#include <stdio.h>
#include <stdlib.h>

#include "avr_uart.h"
#include "sim_avr.h"
#include "sim_elf.h"

static FILE *out;

static void on_byte(struct avr_irq_t *irq, uint32_t value, void *param) {
  (void)irq;
  (void)param;
  fputc((int)(value & 0xff), out);
}

int main(int argc, char **argv) {
  if (argc != 4) {
    fprintf(stderr, "usage: %s firmware.elf seconds out.bin\n", argv[0]);
    return 2;
  }
  elf_firmware_t fw = {0};
  if (elf_read_firmware(argv[1], &fw) != 0) {
    fprintf(stderr, "%s: cannot read the ELF\n", argv[1]);
    return 1;
  }
  avr_t *avr = avr_make_mcu_by_name("atmega328p");
  if (!avr) {
    fprintf(stderr, "simavr has no atmega328p\n");
    return 1;
  }
  avr_init(avr);
  avr_load_firmware(avr, &fw);
  avr->frequency = 16000000;
  out = fopen(argv[3], "wb");
  if (!out) {
    perror(argv[3]);
    return 1;
  }
  // Raw bytes only: no console echo of the UART.
  uint32_t flags = 0;
  avr_ioctl(avr, AVR_IOCTL_UART_GET_FLAGS('0'), &flags);
  flags &= ~AVR_UART_FLAG_STDIO;
  avr_ioctl(avr, AVR_IOCTL_UART_SET_FLAGS('0'), &flags);
  avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUTPUT), on_byte, NULL);
  const avr_cycle_count_t end = (avr_cycle_count_t)(atof(argv[2]) * avr->frequency);
  while (avr->cycle < end) {
    int state = avr_run(avr);
    if (state == cpu_Done || state == cpu_Crashed) {
      fprintf(stderr, "firmware stopped (state %d) at cycle %llu\n", state, (unsigned long long)avr->cycle);
      return 1;
    }
  }
  fclose(out);
  fprintf(stderr, "%s: %.2f simulated s\n", argv[3], (double)avr->cycle / avr->frequency);
  return 0;
}
