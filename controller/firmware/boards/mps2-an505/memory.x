/* QEMU mps2-an505 (Cortex-M33, runs in the secure state): code in SSRAM0's
   secure alias at 0x10000000 (the secure vector table's reset address,
   init-svtor), data in SSRAM1 and SSRAM2's secure aliases at 0x38000000
   (2 + 2 MiB, contiguous). Both MPCs pass secure accesses from reset. */
MEMORY
{
  FLASH : ORIGIN = 0x10000000, LENGTH = 4M
  RAM   : ORIGIN = 0x38000000, LENGTH = 4M
}
