/* A module that exports the OpenImageIO module's entry but a table of another ABI version, as
 * a module left over from an older build would: the loader must refuse it by name, not call it. */
#include "pack/image_module.h"

const mb_oiio_table *mb_oiio_module_table(void)
{
    static const mb_oiio_table table = {.abi_version = MB_OIIO_MODULE_ABI + 1u,
                                        .size = (uint32_t)sizeof(mb_oiio_table)};
    return &table;
}
