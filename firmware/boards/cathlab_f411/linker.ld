/* STM32F411CE: 512 KiB flash at 0x08000000, 128 KiB SRAM at 0x20000000 (RM0383 §2.3, §3.3).
   The budget is far smaller (32 KiB flash, 8 KiB RAM); the size report checks it. */
MEMORY
{
  FLASH (rx) : ORIGIN = 0x08000000, LENGTH = 512K
  RAM (rwx)  : ORIGIN = 0x20000000, LENGTH = 128K
}
STACK_SIZE = 2048;
INCLUDE linker_common.ld
