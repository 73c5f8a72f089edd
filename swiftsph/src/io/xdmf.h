/* xdmf.h - the XDMF description of a snapshot series (<basename>.xmf beside
 * the snapshots), through which ParaView and VisIt open the whole series:
 * one time step per snapshot, one point set per particle type with its
 * Coordinates as geometry and every scalar (N) and vector (N x 3) dataset
 * of the type as a point attribute, each pointing at its HDF5 dataset.
 *
 * The description is read from the snapshot files themselves (types,
 * shapes and times), so it cannot disagree with them; the whole file is
 * rewritten after each snapshot, through a temporary renamed when complete
 * (atomic_file.h), so a viewer never reads half a file. */
#ifndef SWIFTSPH_IO_XDMF_H
#define SWIFTSPH_IO_XDMF_H

#include "error.h"

/* Writes xmf_path describing the `count` snapshots, given by their file
 * names in the directory of xmf_path (the XMF file refers to them by those
 * names, so the directory can be moved as a whole).  A snapshot that does
 * not exist (deleted by the user) is left out.  Returns 0, or -1 with e
 * naming the XMF file and the snapshot or step that failed; nothing is
 * printed. */
int xdmf_write_series(const char *xmf_path, const char *const *snapshots, int count,
                      struct sph_error *e);

#endif
