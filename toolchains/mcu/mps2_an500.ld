/* Linker script: Arm MPS2 board with the AN500 FPGA image (Cortex-M7), as QEMU 7.2 models it
 * (hw/arm/mps2.c, machine mps2-an500):
 *   0x00000000 .. 0x003fffff  ZBT SSRAM1, 4 MB  (mirror at 0x00400000); the CPU boots from here
 *   0x20000000 .. 0x203fffff  ZBT SSRAM2&3, 4 MB (mirror at 0x20400000)
 *   0x60000000 .. 0x60ffffff  PSRAM, 16 MB (unused here)
 * AN500 has no block RAM (unlike AN385/AN386). SSRAM1 plays the role of flash: vector table,
 * code, read-only data and the initial values of .data (copied to SSRAM2&3 by the reset
 * handler, as on a flash-based part). SSRAM2&3 holds .data, .bss, the heap and the stack.
 */
MEMORY
{
  CODE (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
  RAM  (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}

ENTRY(Reset_Handler)

/* Stack at the top of RAM; the heap (newlib's _sbrk, used by stdio buffers) runs from the end
 * of .bss up to the stack's lowest address. Neither is a section, so arm-none-eabi-size
 * reports only what the program really occupies. */
STACK_SIZE = DEFINED(STACK_SIZE) ? STACK_SIZE : 0x8000;
MIN_HEAP_SIZE = DEFINED(MIN_HEAP_SIZE) ? MIN_HEAP_SIZE : 0x2000;

SECTIONS
{
  .isr_vector ORIGIN(CODE) :
  {
    KEEP(*(.isr_vector))
  } > CODE

  .text :
  {
    *(.text .text.* .gnu.linkonce.t.*)
    *(.glue_7) *(.glue_7t) *(.vfp11_veneer) *(.v4_bx)
    KEEP(*(.init))
    KEEP(*(.fini))
    *(.rodata .rodata.* .gnu.linkonce.r.*)
    . = ALIGN(4);
  } > CODE

  .ARM.extab : { *(.ARM.extab* .gnu.linkonce.armextab.*) } > CODE
  .ARM.exidx :
  {
    __exidx_start = .;
    *(.ARM.exidx* .gnu.linkonce.armexidx.*)
    __exidx_end = .;
  } > CODE

  .preinit_array :
  {
    PROVIDE_HIDDEN(__preinit_array_start = .);
    KEEP(*(.preinit_array*))
    PROVIDE_HIDDEN(__preinit_array_end = .);
  } > CODE
  .init_array :
  {
    PROVIDE_HIDDEN(__init_array_start = .);
    KEEP(*(SORT(.init_array.*)))
    KEEP(*(.init_array*))
    PROVIDE_HIDDEN(__init_array_end = .);
  } > CODE
  .fini_array :
  {
    PROVIDE_HIDDEN(__fini_array_start = .);
    KEEP(*(SORT(.fini_array.*)))
    KEEP(*(.fini_array*))
    PROVIDE_HIDDEN(__fini_array_end = .);
  } > CODE

  .data : ALIGN(8)
  {
    __data_start__ = .;
    *(.data .data.* .gnu.linkonce.d.*)
    . = ALIGN(8);
    __data_end__ = .;
  } > RAM AT > CODE
  __data_load__ = LOADADDR(.data);

  .bss (NOLOAD) : ALIGN(8)
  {
    __bss_start__ = .;
    *(.bss .bss.* .gnu.linkonce.b.*)
    *(COMMON)
    . = ALIGN(8);
    __bss_end__ = .;
  } > RAM

  /* Heap: newlib's _sbrk starts at `end` and stops at __heap_limit. */
  end = ALIGN(__bss_end__, 8);
  PROVIDE(_end = end);
  __stack_top__ = ORIGIN(RAM) + LENGTH(RAM);
  __stack_limit__ = __stack_top__ - STACK_SIZE;
  __heap_limit = __stack_limit__;
  ASSERT(end + MIN_HEAP_SIZE <= __stack_limit__, "mps2_an500.ld: RAM overflow (data + bss + heap + stack > 4 MB)")

  /DISCARD/ : { *(.note.GNU-stack) *(.gnu_debuglink) }
}
