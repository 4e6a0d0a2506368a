/* mps2-an386 (QEMU): code in ZBT SSRAM1 at 0x0, data in SSRAM2/3 at
 * 0x20000000. QEMU loads every segment where it is linked, so .data needs
 * no copy. */
MEMORY {
  CODE (rx) : ORIGIN = 0x00000000, LENGTH = 4M
  RAM (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}
ENTRY(Reset_Handler)
SECTIONS {
  .text : {
    KEEP(*(.vectors))
    *(.text*) *(.rodata*)
    KEEP(*(.init)) KEEP(*(.fini))
    . = ALIGN(4);
    __preinit_array_start = .; KEEP(*(.preinit_array)) __preinit_array_end = .;
    __init_array_start = .; KEEP(*(.init_array*)) __init_array_end = .;
    __fini_array_start = .; KEEP(*(.fini_array*)) __fini_array_end = .;
  } > CODE
  .ARM.exidx : { *(.ARM.exidx*) } > CODE
  .data : { *(.data*) } > RAM
  .bss (NOLOAD) : {
    . = ALIGN(4); __bss_start__ = .; *(.bss*) *(COMMON) . = ALIGN(4); __bss_end__ = .;
  } > RAM
  . = ALIGN(8);
  end = .; __end__ = .; _end = .;
  __heap_limit = ORIGIN(RAM) + LENGTH(RAM) - 0x10000;
  __stack = ORIGIN(RAM) + LENGTH(RAM);
}
