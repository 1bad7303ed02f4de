/* Linker script for QEMU mps2-an386 / mps2-an500 (the AN385-family memory map of QEMU 7.2
 * hw/arm/mps2.c): the image in ZBT SSRAM1 at 0x00000000 (QEMU's -kernel loads it there and
 * reads the vector table from address 0), data and stacks in ZBT SSRAM2&3 at 0x20000000.
 * Both are 4 MiB; the footprint budget the firmware must meet is far smaller and is checked by
 * a test (tests/pil/budgets.json), not by these region sizes. */
MEMORY
{
  IMAGE (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}

/* The main stack: exceptions (the SysTick loop tick) run on it too. Checked against the
 * measured worst case of the tick call tree by tests/pil (stack budget). */
__main_stack_size = DEFINED(__main_stack_size) ? __main_stack_size : 8K;

ENTRY(Reset_Handler)

SECTIONS
{
  .text :
  {
    KEEP(*(.vectors))
    *(.text .text.*)
    *(.rodata .rodata.*)
    . = ALIGN(4);
    __preinit_array_start = .;
    KEEP(*(.preinit_array))
    __preinit_array_end = .;
    __init_array_start = .;
    KEEP(*(SORT(.init_array.*)))
    KEEP(*(.init_array))
    __init_array_end = .;
    . = ALIGN(4);
  } > IMAGE

  /* Unwind tables: -fno-exceptions code needs none, but libgcc objects may carry them. */
  .ARM.exidx : { *(.ARM.exidx* .gnu.linkonce.armexidx.*) } > IMAGE

  .data : ALIGN(4)
  {
    __data_start = .;
    *(.data .data.*)
    . = ALIGN(4);
    __data_end = .;
  } > RAM AT > IMAGE
  __data_load_start = LOADADDR(.data);

  .bss (NOLOAD) : ALIGN(4)
  {
    __bss_start = .;
    *(.bss .bss.* COMMON)
    . = ALIGN(4);
    __bss_end = .;
  } > RAM

  .stack (NOLOAD) : ALIGN(8)
  {
    __stack_limit = .;
    . += __main_stack_size;
    . = ALIGN(8);
    __stack_top = .;
  } > RAM

  /DISCARD/ : { *(.ARM.attributes.discard) }
}
