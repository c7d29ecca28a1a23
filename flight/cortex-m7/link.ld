/*
 * The Cortex-M7 image's memory map (make flight, scripts/flight.sh): 2 MiB
 * of flash at 0x08000000 and 512 KiB of SRAM at 0x20000000, as on an
 * STM32F7 or H7 class part; the stack grows down from the top of SRAM, and
 * STACK_RESERVE bytes of it are reserved so that the link fails if .data,
 * .bss and the stack do not fit together.
 */
ENTRY(Reset_Handler)

MEMORY {
  FLASH (rx)  : ORIGIN = 0x08000000, LENGTH = 2M
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 512K
}

STACK_RESERVE = 0x8000; /* 32 KiB */
_estack = ORIGIN(RAM) + LENGTH(RAM);

SECTIONS {
  .isr_vector : { KEEP(*(.isr_vector)) } > FLASH
  .text : {
    *(.text*)
    *(.rodata*)
    . = ALIGN(4);
  } > FLASH
  /* The unwind index of the C library's objects (the image's own code has none: -fno-exceptions). */
  .ARM.exidx : {
    __exidx_start = .;
    *(.ARM.exidx*)
    __exidx_end = .;
  } > FLASH
  /* No static constructors: the reset handler runs none. */
  .init_array : { KEEP(*(.init_array*)) } > FLASH
  ASSERT(SIZEOF(.init_array) == 0, "a static constructor in the flight image: the reset handler does not run it")
  _sidata = LOADADDR(.data);
  .data : {
    . = ALIGN(4);
    _sdata = .;
    *(.data*)
    . = ALIGN(4);
    _edata = .;
  } > RAM AT > FLASH
  .bss (NOLOAD) : {
    . = ALIGN(4);
    _sbss = .;
    *(.bss*)
    *(COMMON)
    . = ALIGN(4);
    _ebss = .;
  } > RAM
  .stack (NOLOAD) : {
    . = ALIGN(8);
    . = . + STACK_RESERVE;
  } > RAM
  /* newlib's sbrk, if anything pulled in the heap, would need it: defined so that the
     link completes and the symbol check (check_symbols.sh) names what did. */
  end = _ebss;
}
