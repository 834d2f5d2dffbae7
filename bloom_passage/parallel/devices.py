"""Which EGL device a worker takes on a machine with several: egl_devices lists this
machine's (EGL_EXT_device_enumeration, through ctypes), choose_device picks one from the
GPU Ray gave the worker, or from its rank. Uses nothing else of the package."""

from __future__ import annotations

import ctypes
import ctypes.util

_EGL_CUDA_DEVICE_NV = 0x323A


def egl_devices() -> list[int | None]:
    """One entry per EGL device of this machine (EGL_EXT_device_enumeration), in the order
    glcontext's device_index counts them: the CUDA index of an NVIDIA device
    (EGL_CUDA_DEVICE_NV), else None. Empty where EGL lacks the extension."""
    try:
        egl = ctypes.CDLL(ctypes.util.find_library("EGL") or "libEGL.so.1")
    except OSError:
        return []
    lookup = egl.eglGetProcAddress
    lookup.restype, lookup.argtypes = ctypes.c_void_p, [ctypes.c_char_p]
    query_address = lookup(b"eglQueryDevicesEXT")
    if not query_address:
        return []
    query = ctypes.CFUNCTYPE(
        ctypes.c_uint, ctypes.c_int, ctypes.POINTER(ctypes.c_void_p), ctypes.POINTER(ctypes.c_int)
    )(query_address)
    devices, found = (ctypes.c_void_p * 32)(), ctypes.c_int(0)
    if not query(32, devices, ctypes.byref(found)):
        return []
    attrib_address = lookup(b"eglQueryDeviceAttribEXT")
    attrib = (
        ctypes.CFUNCTYPE(ctypes.c_uint, ctypes.c_void_p, ctypes.c_int, ctypes.POINTER(ctypes.c_ssize_t))(attrib_address)
        if attrib_address
        else None
    )
    out = []
    for i in range(found.value):
        value = ctypes.c_ssize_t(-1)
        cuda = attrib is not None and attrib(devices[i], _EGL_CUDA_DEVICE_NV, ctypes.byref(value))
        out.append(int(value.value) if cuda else None)
    return out


def choose_device(rank: int, gpu_ids: list, devices: list) -> int | None:
    """The EGL device index a worker takes: the device of the GPU Ray gave it (by CUDA index
    where EGL tells it, else the GPU id as the index), or, with no GPU from Ray on a machine
    of several EGL devices, device rank mod their number; None (the default device) when
    there is one device or none."""
    if gpu_ids:
        gpu = int(gpu_ids[0])
        if gpu in devices:
            return devices.index(gpu)
        return gpu if gpu < len(devices) else None
    if len(devices) > 1:
        return rank % len(devices)
    return None
