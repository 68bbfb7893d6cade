#!/usr/bin/env python3
"""Writes the hand-made regression inputs of regressions/ from the seed corpus: each one is a
shape of damage that once needed (or would need) a check in the reader. Fuzzer-found crashers
are added to regressions/ as they are, next to these. Usage: python3 make_regression_inputs.py"""
import json
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))


def split(glb):
    json_len = struct.unpack_from('<I', glb, 12)[0]
    doc = json.loads(glb[20:20 + json_len].decode())
    rest = glb[20 + json_len:]
    bin_chunk = rest[8:8 + struct.unpack_from('<I', rest, 0)[0]] if len(rest) >= 8 else b''
    return doc, bin_chunk


def join(text, bin_chunk):
    text = text.encode()
    text += b' ' * (-len(text) % 4)
    body = struct.pack('<II', len(text), 0x4E4F534A) + text
    if bin_chunk:
        body += struct.pack('<II', len(bin_chunk), 0x004E4942) + bin_chunk
    return struct.pack('<III', 0x46546C67, 2, 12 + len(body)) + body


def edit(name, source, change):
    with open(os.path.join(HERE, 'corpus', source), 'rb') as f:
        doc, bin_chunk = split(f.read())
    change(doc)
    write(name, join(json.dumps(doc), bin_chunk))


def write(name, data):
    with open(os.path.join(HERE, 'regressions', name), 'wb') as f:
        f.write(data)


def ext(doc):
    return doc['extensions']['FACET_talking_head']


def draco(doc):
    return doc['meshes'][1]['primitives'][0]['extensions']['KHR_draco_mesh_compression']


write('deep_nesting.glb', join('{"asset":{"version":"2.0"},"x":' + '[' * 50000 + ']' * 50000 + '}', b''))
with open(os.path.join(HERE, 'corpus', 'tiny.glb'), 'rb') as f:
    tiny = bytearray(f.read())
huge = bytearray(tiny)
struct.pack_into('<I', huge, 8, 0xFFFFFFF0)
write('header_length_huge.glb', bytes(huge))
edit('draco_missing_attribute.glb', 'tiny_draco.glb', lambda d: draco(d)['attributes'].update(TEXCOORD_1=77))
edit('draco_bufferview_out_of_range.glb', 'tiny_draco.glb', lambda d: draco(d).update(bufferView=9999))
edit('draco_bad_index_type.glb', 'tiny_draco.glb',
     lambda d: d['accessors'][d['meshes'][1]['primitives'][0]['indices']].update(componentType=5126))
edit('accessor_count_huge.glb', 'tiny.glb', lambda d: d['accessors'][0].update(count=2000000000))
edit('bufferview_past_buffer.glb', 'tiny.glb', lambda d: d['bufferViews'][0].update(byteOffset=1 << 29))
edit('sparse_accessor.glb', 'tiny.glb',
     lambda d: d['accessors'][0].update(sparse={'count': 1, 'indices': {'bufferView': 0, 'componentType': 5123},
                                               'values': {'bufferView': 0}}))
edit('image_huge_declared.glb', 'tiny.glb', lambda d: ext(d)['views'][0]['mask'].update(width=16384, height=16384))
edit('extension_not_object.glb', 'tiny.glb', lambda d: d['extensions'].update(FACET_talking_head=[1, 2]))
edit('node_child_cycle_index.glb', 'tiny.glb', lambda d: d['nodes'][0].update(children=[0, 99]))
edit('buffer_uri.glb', 'tiny.glb', lambda d: d['buffers'][0].update(uri='/etc/passwd'))
