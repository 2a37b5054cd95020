"""Writes a case back as TOML. A case file is flat: [section] tables of numbers, integers, strings and
arrays of numbers (core/case_schema.hpp), so this small writer covers it; the standard library reads
TOML (tomllib) but does not write it."""

import math


def _value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        # repr is the shortest text that reads back as the same double
        return repr(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    raise TypeError(f"cannot write {type(v).__name__} as TOML")


def dumps(data):
    lines = []
    for section, table in data.items():
        if lines:
            lines.append("")
        lines.append(f"[{section}]")
        for key, v in table.items():
            lines.append(f"{key} = {_value(v)}")
    return "\n".join(lines) + "\n"
