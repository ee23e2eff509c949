/* STM32F205RF as qemu's netduino2: 1 MiB flash at 0x08000000 (qemu boots from there),
   128 KiB SRAM at 0x20000000 (RM0033 §2.3). */
MEMORY
{
  FLASH (rx) : ORIGIN = 0x08000000, LENGTH = 1024K
  RAM (rwx)  : ORIGIN = 0x20000000, LENGTH = 128K
}
STACK_SIZE = 2048;
INCLUDE linker_common.ld
