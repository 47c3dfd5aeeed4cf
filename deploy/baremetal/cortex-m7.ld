/*
 * Minimal linker script for a Cortex-M7 with FPv5-D16 (double-precision FPU), laid out like the
 * STM32F7/H7 family: 1 MiB of flash at 0x08000000, 128 KiB of tightly-coupled data RAM (DTCM) at
 * 0x20000000. The Cortex-M4F image (single-precision FPU) uses it too: STM32F405/407 have the
 * same map (1 MiB flash at 0x08000000, 112 + 16 KiB contiguous SRAM at 0x20000000). Adjust MEMORY
 * for the real part; nothing else depends on the addresses.
 *
 * The stack is a fixed NOLOAD section at the top of RAM, so `size` reports it as RAM and the link
 * fails when data + bss + stack do not fit. CRANE_STACK_SIZE must cover the worst-case stack of the
 * deepest public function (docs/DEPLOYMENT.md, tools/check_baremetal.sh checks the margin). There
 * is no heap section: nothing may call malloc (the link map check proves it).
 */
ENTRY(Reset_Handler)

CRANE_STACK_SIZE = DEFINED(CRANE_STACK_SIZE) ? CRANE_STACK_SIZE : 0x1000;

MEMORY
{
  FLASH (rx)  : ORIGIN = 0x08000000, LENGTH = 1024K
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 128K
}

SECTIONS
{
  .isr_vector : ALIGN(4)
  {
    KEEP(*(.isr_vector))
  } > FLASH

  .text : ALIGN(4)
  {
    *(.text .text.*)
    *(.rodata .rodata.*)
    *(.glue_7) *(.glue_7t) *(.vfp11_veneer) *(.v4_bx)
    . = ALIGN(4);
  } > FLASH

  .ARM.extab : { *(.ARM.extab* .gnu.linkonce.armextab.*) } > FLASH
  .ARM.exidx : { __exidx_start = .; *(.ARM.exidx* .gnu.linkonce.armexidx.*) __exidx_end = .; } > FLASH

  /* constructors are not used (C only); keep the sections so a stray one is visible in the map */
  .init_array : { KEEP(*(.init_array*)) } > FLASH
  .fini_array : { KEEP(*(.fini_array*)) } > FLASH

  _sidata = LOADADDR(.data);
  .data : ALIGN(4)
  {
    _sdata = .;
    *(.data .data.*)
    . = ALIGN(4);
    _edata = .;
  } > RAM AT > FLASH

  .bss (NOLOAD) : ALIGN(4)
  {
    _sbss = .;
    *(.bss .bss.*)
    *(COMMON)
    . = ALIGN(4);
    _ebss = .;
  } > RAM

  .stack (NOLOAD) : ALIGN(8)
  {
    _sstack = .;
    . = . + CRANE_STACK_SIZE;
    . = ALIGN(8);
    _estack = .;
  } > RAM

  /DISCARD/ : { *(.note.GNU-stack) *(.gnu_debuglink) }
}
