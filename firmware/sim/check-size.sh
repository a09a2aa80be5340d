#!/bin/sh
# Fail the build when the ELF's flash (text + data) or static RAM (data + bss) exceeds the ATmega328P's.
# Usage: check-size.sh file.elf FLASH_MAX RAM_MAX
set -eu
set -- "$1" "$2" "$3" $(avr-size -A "$1" | awk '$1==".text"{t=$2} $1==".data"{d=$2} $1==".bss"{b=$2} END{print t+0, d+0, b+0}')
elf=$1 flash_max=$2 ram_max=$3 text=$4 data=$5 bss=$6
flash=$((text + data)) ram=$((data + bss))
echo "$elf: flash $flash of $flash_max bytes, RAM $ram of $ram_max bytes (static; the rest is stack)"
if [ "$flash" -gt "$flash_max" ] || [ "$ram" -gt "$ram_max" ]; then
  echo "$elf: too big for the ATmega328P" >&2
  rm -f "$elf"
  exit 1
fi
