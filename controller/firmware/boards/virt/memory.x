/* QEMU virt (riscv32): DRAM at 0x80000000 (128 MiB by default). With
   -bios none the reset vector jumps to the image's entry; the first 4 MiB
   hold code and constants, the next 4 MiB the statics and the stack (the
   same split as the MPS2 images). */
MEMORY
{
  FLASH : ORIGIN = 0x80000000, LENGTH = 4M
  RAM   : ORIGIN = 0x80400000, LENGTH = 4M
}
