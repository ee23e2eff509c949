"""kisch — a small writer for KiCad 9 schematic (.kicad_sch) and symbol library (.kicad_sym) text.

design note
-----------
The controller schematic is described in python (gen_schematic.py) and written out as plain
KiCad s-expression text, so that it is reviewable in a diff and needs no KiCad symbol library
package: every symbol the board uses is defined here and embedded in the schematic's own
lib_symbols (and mirrored into cathlab.kicad_sym, which the project's sym-lib-table names, so
that KiCad's ERC finds the library it was drawn from).

Connectivity is by net labels: every used pin gets a 2.54 mm wire stub pointing away from the
symbol body, and a local label (or a power symbol for supply nets) at the stub's far end. Unused
pins get a no-connect flag on the pin end. All pin ends sit on the 1.27 mm connection grid.

Coordinates: symbol libraries are y-up, schematics are y-down (KiCad convention); a placed
symbol at (X, Y) with rotation 0 puts a library pin at (px, py) on the sheet at (X+px, Y-py).
Rotation is counter-clockwise on screen.
"""

from __future__ import annotations

import math
import uuid
from dataclasses import dataclass, field

NS = uuid.UUID("6c1f3b0e-8a4d-4a52-9a5e-0c47a9b1d311")   # fixed namespace: stable uuids across runs
GRID = 1.27
STUB = 2.54
FONT = "(effects (font (size 1.27 1.27)))"
FONT_HIDE = "(effects (font (size 1.27 1.27)) (hide yes))"


def uid(*parts: str) -> str:
    return str(uuid.uuid5(NS, "/".join(parts)))


def q(s: str) -> str:
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"') + '"'


def f(v: float) -> str:
    # kicad writes up to 4 decimals; snap to 1e-4 to avoid -0 and float noise
    v = round(v, 4)
    if v == 0:
        v = 0.0
    s = f"{v:.4f}".rstrip("0").rstrip(".")
    return s if s else "0"


@dataclass
class Pin:
    number: str
    name: str
    etype: str            # input output bidirectional tri_state passive power_in power_out open_collector no_connect free unspecified
    x: float              # connection point, library coordinates (y up)
    y: float
    angle: int            # direction from the connection point into the body: 0 right, 90 up, 180 left, 270 down
    length: float = 2.54
    hidden: bool = False


@dataclass
class Graphic:
    text: str             # one s-expression of the symbol body (rectangle, polyline, circle, text)


@dataclass
class Symbol:
    name: str                         # without library prefix
    ref_prefix: str
    pins: list[Pin]
    graphics: list[Graphic] = field(default_factory=list)
    description: str = ""
    power: bool = False
    show_pin_numbers: bool = True
    show_pin_names: bool = True
    pin_name_offset: float = 0.508
    ref_at: tuple[float, float, int] = (0.0, 0.0, 0)
    value_at: tuple[float, float, int] = (0.0, 0.0, 0)
    in_bom: bool = True

    def pin(self, key: str) -> Pin:
        for p in self.pins:
            if p.number == key:
                return p
        for p in self.pins:
            if p.name == key:
                return p
        raise KeyError(f"symbol {self.name}: no pin '{key}'")

    def sexpr(self, lib: str, embedded: bool) -> str:
        full = f"{lib}:{self.name}" if embedded else self.name
        out = [f"(symbol {q(full)}"]
        if self.power:
            out.append("(power)")
        if not self.show_pin_numbers:
            out.append("(pin_numbers (hide yes))")
        pn = f"(pin_names (offset {f(self.pin_name_offset)})"
        pn += ")" if self.show_pin_names else " (hide yes))"
        out.append(pn)
        out.append("(exclude_from_sim no)")
        out.append(f"(in_bom {'yes' if self.in_bom else 'no'})")
        out.append("(on_board yes)")
        rx, ry, ra = self.ref_at
        vx, vy, va = self.value_at
        ref_eff = FONT_HIDE if self.power else FONT
        out.append(f"(property \"Reference\" {q(self.ref_prefix)} (at {f(rx)} {f(ry)} {ra}) {ref_eff})")
        out.append(f"(property \"Value\" {q(self.name)} (at {f(vx)} {f(vy)} {va}) {FONT})")
        out.append(f"(property \"Footprint\" \"\" (at 0 0 0) {FONT_HIDE})")
        out.append(f"(property \"Datasheet\" \"\" (at 0 0 0) {FONT_HIDE})")
        out.append(f"(property \"Description\" {q(self.description)} (at 0 0 0) {FONT_HIDE})")
        out.append(f"(symbol {q(self.name + '_0_1')}")
        for g in self.graphics:
            out.append(g.text)
        out.append(")")
        out.append(f"(symbol {q(self.name + '_1_1')}")
        for p in self.pins:
            hide = " (hide yes)" if p.hidden else ""
            out.append(
                f"(pin {p.etype} line (at {f(p.x)} {f(p.y)} {p.angle}) (length {f(p.length)}){hide} "
                f"(name {q(p.name)} {FONT}) (number {q(p.number)} {FONT}))")
        out.append(")")
        out.append("(embedded_fonts no)")
        out.append(")")
        return "\n".join(out)


def rect(x0, y0, x1, y1, fill="background") -> Graphic:
    return Graphic(f"(rectangle (start {f(x0)} {f(y0)}) (end {f(x1)} {f(y1)}) "
                   f"(stroke (width 0.254) (type default)) (fill (type {fill})))")


def poly(points, width=0.254, fill="none") -> Graphic:
    pts = " ".join(f"(xy {f(x)} {f(y)})" for x, y in points)
    return Graphic(f"(polyline (pts {pts}) (stroke (width {f(width)}) (type default)) (fill (type {fill})))")


def circle(cx, cy, r, fill="none") -> Graphic:
    return Graphic(f"(circle (center {f(cx)} {f(cy)}) (radius {f(r)}) "
                   f"(stroke (width 0.254) (type default)) (fill (type {fill})))")


def ic(name: str, ref: str, left: list, right: list, description: str = "", top: list | None = None,
       bottom: list | None = None, width: float = 20.32) -> Symbol:
    """a box symbol; left/right/top/bottom are lists of (number, name, etype) or None for a gap."""
    top = top or []
    bottom = bottom or []
    rows = max(len(left), len(right), 1)
    h = (rows + 1) * 2.54
    # keep the body edges on the grid so that pin ends are on the 1.27 grid
    ytop = math.ceil((h / 2) / 2.54) * 2.54
    half_w = width / 2
    pins: list[Pin] = []

    def column(items, x, angle):
        y = ytop - 2.54
        for it in items:
            if it is not None:
                num, nm, et = it
                pins.append(Pin(num, nm, et, x, y, angle))
            y -= 2.54
    column(left, -half_w - 2.54, 0)
    column(right, half_w + 2.54, 180)
    ybot = ytop - (rows + 1) * 2.54

    def row(items, y, angle):
        n = len(items)
        x = -(n - 1) * 2.54 / 2
        x = round(x / 2.54) * 2.54
        for it in items:
            if it is not None:
                num, nm, et = it
                pins.append(Pin(num, nm, et, x, y, angle))
            x += 2.54
    row(top, ytop + 2.54, 270)
    row(bottom, ybot - 2.54, 90)
    if top or bottom:
        # top/bottom pins take the corners' space above and below the body: name the part at the right
        ref_at, value_at = (half_w + 1.27, ytop + 1.27, 0), (half_w + 1.27, ybot - 1.27, 0)
    else:
        ref_at, value_at = (-half_w, ytop + 1.27, 0), (-half_w, ybot - 1.27, 0)
    s = Symbol(name, ref, pins, [rect(-half_w, ytop, half_w, ybot)], description,
               ref_at=ref_at, value_at=value_at)
    return s


def two_pin(name: str, ref: str, graphics: list[Graphic], description: str = "",
            names=("~", "~"), etypes=("passive", "passive"), numbers=("1", "2")) -> Symbol:
    """a vertical two-terminal part: pin 1 on top, pin 2 below, ends at +-3.81 mm."""
    pins = [Pin(numbers[0], names[0], etypes[0], 0, 3.81, 270, 1.27),
            Pin(numbers[1], names[1], etypes[1], 0, -3.81, 90, 1.27)]
    return Symbol(name, ref, pins, graphics, description, show_pin_numbers=False, show_pin_names=False,
                  ref_at=(2.54, 1.27, 0), value_at=(2.54, -1.27, 0))


def power_symbol(net: str, ground: bool, driver: bool = False) -> Symbol:
    """a global power port; driver=True makes it a PWR_FLAG-like source."""
    if ground:
        g = [poly([(0, 0), (0, -1.27), (1.27, -1.27), (0, -2.54), (-1.27, -1.27), (0, -1.27)])]
        angle, vat = 270, (0, -3.81, 0)
    else:
        g = [poly([(-0.762, 1.27), (0, 2.54)]), poly([(0, 0), (0, 2.54)]), poly([(0, 2.54), (0.762, 1.27)])]
        angle, vat = 90, (0, 3.556, 0)
    et = "power_out" if driver else "power_in"
    p = Pin("1", net, et, 0, 0, angle, 0, hidden=True)
    return Symbol(net, "#PWR", [p], g, f"power net {net}", power=True, show_pin_numbers=False,
                  show_pin_names=False, value_at=vat, in_bom=False)


def pwr_flag() -> Symbol:
    g = [poly([(0, 0), (0, 1.27), (-1.016, 1.905), (0, 2.54), (1.016, 1.905), (0, 1.27)])]
    p = Pin("1", "pwr", "power_out", 0, 0, 90, 0)
    return Symbol("PWR_FLAG", "#FLG", [p], g, "marks a net as driven by a supply outside the sheet",
                  power=True, show_pin_numbers=False, show_pin_names=False, value_at=(0, 3.81, 0), in_bom=False)


def rot(px: float, py: float, deg: int) -> tuple[float, float]:
    r = math.radians(deg)
    c, s = round(math.cos(r)), round(math.sin(r))
    return px * c - py * s, px * s + py * c


@dataclass
class Placed:
    ref: str
    sym: Symbol
    x: float
    y: float
    rot: int
    value: str
    footprint: str
    fields: dict
    nets: dict            # pin number -> net name, or None for no-connect


class Sheet:
    def __init__(self, project: str, title: str, lib: str = "cathlab", paper: str = "A2"):
        self.project = project
        self.title = title
        self.lib = lib
        self.paper = paper
        self.root = uid(project, "root")
        self.symbols: dict[str, Symbol] = {}
        self.placed: list[Placed] = []
        self.items: list[str] = []
        self.power_nets: dict[str, bool] = {}      # net -> is ground
        self.pwr_count = 0
        self.texts: list[str] = []

    def use(self, sym: Symbol) -> Symbol:
        self.symbols.setdefault(sym.name, sym)
        return self.symbols[sym.name]

    def power(self, net: str, ground: bool = False):
        self.power_nets[net] = ground
        self.use(power_symbol(net, ground))

    def add(self, ref: str, sym: Symbol, x: float, y: float, nets: dict, value: str | None = None,
            footprint: str = "", rot_deg: int = 0, **fields) -> Placed:
        sym = self.use(sym)
        known = {p.number for p in sym.pins}
        for k in nets:
            if k not in known:
                raise KeyError(f"{ref}: symbol {sym.name} has no pin number '{k}'")
        for p in sym.pins:
            if p.number not in nets:
                raise KeyError(f"{ref}: pin {p.number} ({p.name}) of {sym.name} is neither wired nor marked NC")
        pl = Placed(ref, sym, x, y, rot_deg, value or sym.name, footprint, fields, nets)
        self.placed.append(pl)
        return pl

    def text(self, s: str, x: float, y: float, size: float = 2.0):
        self.texts.append(f"(text {q(s)} (exclude_from_sim no) (at {f(x)} {f(y)} 0) "
                          f"(effects (font (size {f(size)} {f(size)})) (justify left bottom)) (uuid {q(uid(self.project, 'text', s, str(x), str(y)))}))")

    def _power_port(self, net: str, x: float, y: float, dx: float, dy: float, key: str) -> str:
        self.pwr_count += 1
        ground = self.power_nets[net]
        # orient the port graphic away from the stub direction
        if ground:
            angle = {(0, 1): 0, (0, -1): 180, (-1, 0): 270, (1, 0): 90}[(dx, dy)]
        else:
            angle = {(0, -1): 0, (0, 1): 180, (-1, 0): 90, (1, 0): 270}[(dx, dy)]
        ref = f"#PWR{self.pwr_count:03d}"
        return self._instance(ref, self.symbols[net], x, y, angle, net, "", {}, key, value_visible=True)

    def flag(self, net: str, x: float, y: float):
        """a PWR_FLAG beside a port of a supply net fed through passive parts (connector, fuse)."""
        self.use(pwr_flag())
        self.pwr_count += 1
        ref = f"#FLG{self.pwr_count:03d}"
        key = f"flag/{net}"
        if self.power_nets[net]:
            # ground: flag pointing up at (x, y), port below
            self.items.append(self._instance(ref, self.symbols["PWR_FLAG"], x, y, 0, "PWR_FLAG", "", {}, key))
            self.items.append(self._wire(x, y, x, y + STUB, key))
            self.items.append(self._net_end(net, x, y + STUB, 0, 1, key))
        else:
            # rail: port pointing up at (x, y), flag hanging below
            self.items.append(self._net_end(net, x, y, 0, -1, key))
            self.items.append(self._wire(x, y, x, y + STUB, key))
            self.items.append(self._instance(ref, self.symbols["PWR_FLAG"], x, y + STUB, 180, "PWR_FLAG", "", {}, key))

    def _wire(self, x0, y0, x1, y1, key) -> str:
        return (f"(wire (pts (xy {f(x0)} {f(y0)}) (xy {f(x1)} {f(y1)})) (stroke (width 0) (type default)) "
                f"(uuid {q(uid(self.project, 'wire', key))}))")

    def _net_end(self, net: str, x: float, y: float, dx: int, dy: int, key: str) -> str:
        if net in self.power_nets:
            return self._power_port(net, x, y, dx, dy, key)
        # label text runs away from the symbol
        angle, just = {(1, 0): (0, "left"), (-1, 0): (180, "right"), (0, -1): (90, "left"),
                       (0, 1): (270, "right")}[(dx, dy)]
        return (f"(label {q(net)} (at {f(x)} {f(y)} {angle}) (effects (font (size 1.27 1.27)) "
                f"(justify {just} bottom)) (uuid {q(uid(self.project, 'label', key))}))")

    def _instance(self, ref, sym: Symbol, x, y, angle, value, footprint, fields, key, value_visible=True) -> str:
        full = f"{self.lib}:{sym.name}"
        out = [f"(symbol (lib_id {q(full)}) (at {f(x)} {f(y)} {angle}) (unit 1) (exclude_from_sim no) "
               f"(in_bom {'yes' if sym.in_bom else 'no'}) (on_board yes) (dnp no)"]
        out.append(f"(uuid {q(uid(self.project, 'sym', key))})")
        rx, ry = rot(sym.ref_at[0], sym.ref_at[1], angle)
        vx, vy = rot(sym.value_at[0], sym.value_at[1], angle)
        ref_eff = FONT_HIDE if sym.power else "(effects (font (size 1.27 1.27)) (justify left))"
        val_eff = "(effects (font (size 1.27 1.27)) (justify left))" if not sym.power else FONT
        out.append(f"(property \"Reference\" {q(ref)} (at {f(x + rx)} {f(y - ry)} 0) {ref_eff})")
        out.append(f"(property \"Value\" {q(value)} (at {f(x + vx)} {f(y - vy)} 0) {val_eff})")
        out.append(f"(property \"Footprint\" {q(footprint)} (at {f(x)} {f(y)} 0) {FONT_HIDE})")
        out.append(f"(property \"Datasheet\" {q(fields.get('Datasheet', ''))} (at {f(x)} {f(y)} 0) {FONT_HIDE})")
        out.append(f"(property \"Description\" {q(sym.description)} (at {f(x)} {f(y)} 0) {FONT_HIDE})")
        for k, v in fields.items():
            if k == "Datasheet":
                continue
            out.append(f"(property {q(k)} {q(v)} (at {f(x)} {f(y)} 0) {FONT_HIDE})")
        for p in sym.pins:
            out.append(f"(pin {q(p.number)} (uuid {q(uid(self.project, 'pin', key, p.number))}))")
        out.append(f"(instances (project {q(self.project)} (path {q('/' + self.root)} "
                   f"(reference {q(ref)}) (unit 1))))")
        out.append(")")
        return "\n".join(out)

    def _emit_placed(self, pl: Placed) -> list[str]:
        items = [self._instance(pl.ref, pl.sym, pl.x, pl.y, pl.rot, pl.value, pl.footprint, pl.fields, pl.ref)]
        ends = []                          # (net, stub end x, y, dx, dy, key) of wired pins
        for p in pl.sym.pins:
            net = pl.nets[p.number]
            px, py = rot(p.x, p.y, pl.rot)
            sx, sy = pl.x + px, pl.y - py
            key = f"{pl.ref}/{p.number}"
            if abs(sx / GRID - round(sx / GRID)) > 1e-6 or abs(sy / GRID - round(sy / GRID)) > 1e-6:
                raise ValueError(f"{key}: pin end ({sx}, {sy}) off the {GRID} mm grid")
            if net is None:
                items.append(f"(no_connect (at {f(sx)} {f(sy)}) (uuid {q(uid(self.project, 'nc', key))}))")
                continue
            # outward: opposite of the pin's direction into the body
            a = math.radians(p.angle + pl.rot)
            ox, oy = -round(math.cos(a)), -round(math.sin(a))
            dx, dy = ox, -oy               # to sheet coordinates (y down)
            if net in self.power_nets and dx != 0:
                # supply ports sit on top/bottom pins only, so that their text never collides
                raise ValueError(f"{key}: supply {net} on a side pin of {pl.sym.name}; move the pin to the top or bottom")
            ex, ey = sx + dx * STUB, sy + dy * STUB
            items.append(self._wire(sx, sy, ex, ey, key))
            ends.append((net, ex, ey, dx, dy, key))
        # neighbouring top/bottom pins on one supply share a single port: chain their stub ends
        done = set()
        for i, (net, ex, ey, dx, dy, key) in enumerate(ends):
            if i in done:
                continue
            if net in self.power_nets:
                group = [i]
                for j in range(i + 1, len(ends)):
                    n2, x2, y2, dx2, dy2, _ = ends[j]
                    px_, py_ = ends[group[-1]][1], ends[group[-1]][2]
                    if n2 == net and (dx2, dy2) == (dx, dy) and y2 == py_ and abs(abs(x2 - px_) - 2.54) < 1e-6:
                        group.append(j)
                    else:
                        break
                for a_, b_ in zip(group, group[1:]):
                    items.append(self._wire(ends[a_][1], ends[a_][2], ends[b_][1], ends[b_][2], ends[b_][5] + "/chain"))
                    if b_ != group[-1]:
                        items.append(f"(junction (at {f(ends[b_][1])} {f(ends[b_][2])}) (diameter 0) (color 0 0 0 0) "
                                     f"(uuid {q(uid(self.project, 'junction', ends[b_][5]))}))")
                done.update(group)
            items.append(self._net_end(net, ex, ey, dx, dy, key))
        return items

    def render(self, date: str, rev: str, company: str, comments: list[str]) -> str:
        body = []
        for pl in self.placed:
            body.extend(self._emit_placed(pl))
        out = ["(kicad_sch", "(version 20250114)", '(generator "eeschema")', '(generator_version "9.0")',
               f"(uuid {q(self.root)})", f"(paper {q(self.paper)})"]
        tb = [f"(title {q(self.title)})", f"(date {q(date)})", f"(rev {q(rev)})", f"(company {q(company)})"]
        for i, c in enumerate(comments, 1):
            tb.append(f"(comment {i} {q(c)})")
        out.append("(title_block " + " ".join(tb) + ")")
        out.append("(lib_symbols")
        for name in sorted(self.symbols):
            out.append(self.symbols[name].sexpr(self.lib, embedded=True))
        out.append(")")
        out.extend(self.texts)
        out.extend(body)
        out.extend(self.items)
        out.append('(sheet_instances (path "/" (page "1")))')
        out.append("(embedded_fonts no)")
        out.append(")")
        return "\n".join(out) + "\n"

    def library(self) -> str:
        out = ["(kicad_symbol_lib", "(version 20241209)", '(generator "kicad_symbol_editor")',
               '(generator_version "9.0")']
        for name in sorted(self.symbols):
            out.append(self.symbols[name].sexpr(self.lib, embedded=False))
        out.append(")")
        return "\n".join(out) + "\n"
