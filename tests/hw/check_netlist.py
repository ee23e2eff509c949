#!/usr/bin/env python3
"""check_netlist — the controller board's exported netlist against the firmware's pin map.

usage: check_netlist.py --pinmap firmware/boards/<board>/pinmap.json [--netlist BOARD.xml]
                        [--wiring devboard-wiring.md --devboard devboard.json] [--self-test]

The netlist is KiCad's XML export (kicad-cli sch export netlist --format kicadxml), made by the
build from hw-schematics/cathlab-controller.kicad_sch. The pin map is the firmware's one file
of the real target. Exit 0 when every check passes, 1 with one line per fault, 2 on bad input.

What is checked
---------------
 * the MCU part and package are the firmware's; every pin of the MCU symbol has the number and
   name of the datasheet (DS10314 Table 8, UFQFPN48) and the pin map's package_pin agrees;
 * each pin map function exists on that pin (DS10314 Table 9 alternate functions, af number
   included); EXTI lines are not shared; no pin or signal is used twice;
 * encoder A/B are channels 1 and 2 (TI1/TI2, the only encoder-mode inputs) of the encoder's
   timer, and a 32-bit counter is on TIM2 or TIM5 (the F411's 32-bit timers);
 * wiring, by following the netlist from the MCU pin through series resistors and buffer
   channels (never through a supply net): encoder A/B/Z reach that encoder's connector pin
   A/B/Z through a Schmitt buffer powered from the MCU's own supply (the 5 V -> 3.3 V level
   handling); UART TX reaches the bridge's RXD and RX its TXD (crossed); pedals reach their
   connector's SIG pin and idle high (internal or external pull-up) when active low; the LED's
   polarity matches `active`; SWDIO/SWCLK reach the SWD header; OSC_IN/OUT reach the crystal,
   whose value is the pin map's hse_hz; no path reaches any other connector, IC or MCU pin;
 * every MCU GPIO that the schematic wires to something is in the pin map;
 * the UART baud rate is within the bridge's limit;
 * every part has a manufacturer, a part number and a footprint (the BOM is orderable).

--wiring TABLE.md --devboard devboard.json checks the dev-board build's wiring table
(hw-schematics/docs/devboard-wiring.md, generated) against the same pin map with the same wiring
rules: every pin map signal has one row, on its pin, at the BlackPill header pin of that MCU pin,
wired to what the rule for its function says (encoder A/B/Z to that encoder's A/B/Z, UART TX to
the bridge's RXD and RX to its TXD, pedals to their SIG, ...), and on no pin the module itself
uses for something else (USB, BOOT1, the KEY button unless the table says so). The netlist is
then optional.

--self-test breaks the pin map and the netlist in known ways (swapped UART, encoder on a
non-timer pin, wrong channel, unwired pin, shorted lines, missing buffer, ...) and requires that
each break is reported: the checks above can fail.
"""

from __future__ import annotations

import argparse
import copy
import json
import os
import re
import sys
import xml.etree.ElementTree as ET
from collections import deque

# ---- DS10314 (STM32F411xC/xE datasheet) Table 8: UFQFPN48 pin numbers
UFQFPN48 = {
    "1": "VBAT", "2": "PC13", "3": "PC14", "4": "PC15", "5": "PH0", "6": "PH1", "7": "NRST",
    "8": "VSSA", "9": "VDDA", "10": "PA0", "11": "PA1", "12": "PA2", "13": "PA3", "14": "PA4",
    "15": "PA5", "16": "PA6", "17": "PA7", "18": "PB0", "19": "PB1", "20": "PB2", "21": "PB10",
    "22": "VCAP_1", "23": "VSS", "24": "VDD", "25": "PB12", "26": "PB13", "27": "PB14", "28": "PB15",
    "29": "PA8", "30": "PA9", "31": "PA10", "32": "PA11", "33": "PA12", "34": "PA13", "35": "VSS",
    "36": "VDD", "37": "PA14", "38": "PA15", "39": "PB3", "40": "PB4", "41": "PB5", "42": "PB6",
    "43": "PB7", "44": "BOOT0", "45": "PB8", "46": "PB9", "47": "VSS", "48": "VDD", "49": "EP",
}

# ---- DS10314 Table 9: the alternate functions this board can use (timers, USARTs, debug)
AF = {
    "PA0": {"TIM2_CH1": 1, "TIM2_ETR": 1, "TIM5_CH1": 2, "USART2_CTS": 7},
    "PA1": {"TIM2_CH2": 1, "TIM5_CH2": 2, "USART2_RTS": 7},
    "PA2": {"TIM2_CH3": 1, "TIM5_CH3": 2, "TIM9_CH1": 3, "USART2_TX": 7},
    "PA3": {"TIM2_CH4": 1, "TIM5_CH4": 2, "TIM9_CH2": 3, "USART2_RX": 7},
    "PA4": {"USART2_CK": 7},
    "PA5": {"TIM2_CH1": 1, "TIM2_ETR": 1},
    "PA6": {"TIM1_BKIN": 1, "TIM3_CH1": 2},
    "PA7": {"TIM1_CH1N": 1, "TIM3_CH2": 2},
    "PA8": {"TIM1_CH1": 1, "USART1_CK": 7},
    "PA9": {"TIM1_CH2": 1, "USART1_TX": 7},
    "PA10": {"TIM1_CH3": 1, "USART1_RX": 7},
    "PA11": {"TIM1_CH4": 1, "USART1_CTS": 7, "USART6_TX": 8},
    "PA12": {"TIM1_ETR": 1, "USART1_RTS": 7, "USART6_RX": 8},
    "PA13": {"SWDIO": 0},
    "PA14": {"SWCLK": 0},
    "PA15": {"JTDI": 0, "TIM2_CH1": 1, "TIM2_ETR": 1, "USART1_TX": 7},
    "PB0": {"TIM1_CH2N": 1, "TIM3_CH3": 2},
    "PB1": {"TIM1_CH3N": 1, "TIM3_CH4": 2},
    "PB2": {},
    "PB3": {"SWO": 0, "TIM2_CH2": 1, "USART1_RX": 7},
    "PB4": {"NJTRST": 0, "TIM3_CH1": 2},
    "PB5": {"TIM3_CH2": 2},
    "PB6": {"TIM4_CH1": 2, "USART1_TX": 7},
    "PB7": {"TIM4_CH2": 2, "USART1_RX": 7},
    "PB8": {"TIM4_CH3": 2, "TIM10_CH1": 3},
    "PB9": {"TIM4_CH4": 2, "TIM11_CH1": 3},
    "PB10": {"TIM2_CH3": 1},
    "PB12": {"TIM1_BKIN": 1},
    "PB13": {"TIM1_CH1N": 1},
    "PB14": {"TIM1_CH2N": 1},
    "PB15": {"TIM1_CH3N": 1},
    "PC13": {}, "PC14": {}, "PC15": {},
    "PH0": {"RCC_OSC_IN": None}, "PH1": {"RCC_OSC_OUT": None},
}
TIMER_BITS = {"TIM2": 32, "TIM5": 32, "TIM1": 16, "TIM3": 16, "TIM4": 16, "TIM9": 16, "TIM10": 16, "TIM11": 16}
PACKAGE_FOOTPRINT = {"UFQFPN48": "QFN-48"}
BRIDGE_MAX_BAUD = {"CP2102N": 3_000_000, "FT231X": 3_000_000}
GPIO_RE = re.compile(r"^P[A-H]\d{1,2}$")


class InputError(Exception):
    pass


# ---- netlist ----------------------------------------------------------------------------------

class Netlist:
    def __init__(self):
        self.comps: dict[str, dict] = {}        # ref -> {value, footprint, part, fields}
        self.nets: dict[str, list] = {}         # net -> [(ref, pin, function, type)]
        self.pin_net: dict[tuple, str] = {}     # (ref, pin) -> net

    @staticmethod
    def load(path: str) -> "Netlist":
        try:
            root = ET.parse(path).getroot()
        except (OSError, ET.ParseError) as e:
            raise InputError(f"netlist {path}: {e}") from e
        nl = Netlist()
        comps = root.find("components")
        nets = root.find("nets")
        if comps is None or nets is None:
            raise InputError(f"netlist {path}: no <components> or <nets> (not a kicadxml netlist?)")
        for c in comps.findall("comp"):
            ref = c.get("ref")
            fields = {f.get("name"): (f.text or "") for f in c.iter("field")}
            lib = c.find("libsource")
            nl.comps[ref] = {"value": c.findtext("value", ""), "footprint": c.findtext("footprint", ""),
                             "part": lib.get("part") if lib is not None else "", "fields": fields}
        for n in nets.findall("net"):
            name = n.get("name", "").lstrip("/")
            nodes = []
            for node in n.findall("node"):
                ref, pin = node.get("ref"), node.get("pin")
                if ref not in nl.comps:
                    raise InputError(f"netlist {path}: net {name} names unknown component {ref}")
                nodes.append((ref, pin, node.get("pinfunction", ""), node.get("pintype", "")))
                nl.pin_net[(ref, pin)] = name
            nl.nets[name] = nodes
        return nl

    def role(self, ref: str) -> str:
        return self.comps[ref]["fields"].get("Role", "")

    def by_role(self, role: str) -> list[str]:
        return sorted(r for r in self.comps if self.role(r) == role)

    def is_supply(self, net: str) -> bool:
        if net.startswith("+") or net in ("GND", "VBUS") or net.startswith("GND"):
            return True
        return any(t.startswith("power") for _, _, _, t in self.nets.get(net, []))

    def pins_of(self, ref: str) -> list[tuple]:
        out = []
        for net, nodes in self.nets.items():
            for r, p, fn, t in nodes:
                if r == ref:
                    out.append((p, fn, t, net))
        return out

    def net_of_function(self, ref: str, function: str) -> tuple[str | None, str | None]:
        for p, fn, _, net in self.pins_of(ref):
            if fn == function:
                return p, net
        return None, None


BUFFER_PAIRS = {"1A": "1Y", "2A": "2Y", "3A": "3Y"}


def is_resistor(nl: Netlist, ref: str) -> bool:
    return nl.comps[ref]["part"] == "R"


def is_buffer(nl: Netlist, ref: str) -> bool:
    return nl.role(ref).startswith("buffer.")


def follow(nl: Netlist, ref: str, pin: str):
    """walk from (ref, pin) through series resistors and buffer channels, never into supplies.

    returns (endpoints, buffers, pulls): endpoints = {(ref, pin, function)} of the parts reached
    that are not passives shunting to a supply; buffers = [(buffer ref, entered-at function)];
    pulls = [(resistor ref, supply net, crossed_buffer)] resistors from the path to a supply."""
    start = nl.pin_net.get((ref, pin))
    endpoints, buffers, pulls = set(), [], []
    if start is None:
        return endpoints, buffers, pulls
    seen = {start}
    skip = {(ref, pin)}          # pins already walked through (the start, the far side of a part)
    queue = deque([(start, False)])
    while queue:
        net, crossed = queue.popleft()
        for r, p, fn, _ in nl.nets[net]:
            if (r, p) in skip:
                continue
            if is_resistor(nl, r):
                other = "2" if p == "1" else "1"
                onet = nl.pin_net.get((r, other))
                if onet is None:
                    continue
                if nl.is_supply(onet):
                    pulls.append((r, onet, crossed))
                elif onet not in seen:
                    seen.add(onet)
                    skip.add((r, other))
                    queue.append((onet, crossed))
                continue
            if is_buffer(nl, r) and (fn in BUFFER_PAIRS or fn in BUFFER_PAIRS.values()):
                mate = BUFFER_PAIRS.get(fn) or next(a for a, y in BUFFER_PAIRS.items() if y == fn)
                mp, mnet = nl.net_of_function(r, mate)
                buffers.append((r, fn))
                if mnet is not None and mnet not in seen and not nl.is_supply(mnet):
                    seen.add(mnet)
                    skip.add((r, mp))
                    queue.append((mnet, True))
                continue
            # shunt passives (tvs, capacitor) to a supply are not endpoints
            part = nl.comps[r]["part"]
            if part in ("C", "TVS_Bidir"):
                others = [n for (rr, pp), n in nl.pin_net.items() if rr == r and pp != p]
                if others and all(nl.is_supply(n) for n in others):
                    continue
            endpoints.add((r, p, fn))
    return endpoints, buffers, pulls


# ---- pin map ----------------------------------------------------------------------------------

def load_pinmap(path: str) -> dict:
    try:
        with open(path, encoding="utf-8") as fh:
            pm = json.load(fh)
    except OSError as e:
        raise InputError(f"pinmap {path}: {e}") from e
    except json.JSONDecodeError as e:
        raise InputError(f"pinmap {path}: line {e.lineno} column {e.colno}: {e.msg}") from e
    validate_pinmap(pm, path)
    return pm


def validate_pinmap(pm, path="pinmap"):
    if not isinstance(pm, dict):
        raise InputError(f"{path}: top level is not an object")
    for key in ("mcu", "package", "pins", "uart", "encoders", "clocks"):
        if key not in pm:
            raise InputError(f"{path}: missing field '{key}'")
    if not isinstance(pm["pins"], list) or not pm["pins"]:
        raise InputError(f"{path}: 'pins' must be a non-empty list")
    for i, p in enumerate(pm["pins"]):
        if not isinstance(p, dict):
            raise InputError(f"{path}: pins[{i}] is not an object")
        for key in ("signal", "pin", "function"):
            if not isinstance(p.get(key), str) or not p[key]:
                raise InputError(f"{path}: pins[{i}]: missing or non-string '{key}'")
        if "package_pin" in p and not isinstance(p["package_pin"], int):
            raise InputError(f"{path}: pins[{i}] ({p['signal']}): 'package_pin' must be an integer")
    for axis, e in pm["encoders"].items():
        if not isinstance(e, dict) or "timer" not in e:
            raise InputError(f"{path}: encoders.{axis}: missing 'timer'")
    if not isinstance(pm["uart"], dict) or "peripheral" not in pm["uart"]:
        raise InputError(f"{path}: uart: missing 'peripheral'")


# ---- the checks -------------------------------------------------------------------------------

def axis_prefix(pm: dict, axis: str):
    """the ENC_<prefix>_A/B/Z signal prefix of an encoder axis (INS for insertion), or None"""
    prefix = None
    for p in pm["pins"]:
        m = re.fullmatch(r"ENC_([A-Z]+)_([ABZ])", p["signal"])
        if m and axis.upper().startswith(m.group(1)):
            prefix = m.group(1)
    return prefix


def check(nl: Netlist, pm: dict) -> tuple[list[str], list[str]]:
    errors: list[str] = []
    passed: list[str] = []

    def ok(msg):
        passed.append(msg)

    # -- mcu part, package, symbol pins against the datasheet
    mcus = nl.by_role("mcu")
    if len(mcus) != 1:
        return [f"schematic: expected one part with Role=mcu, found {mcus}"], passed
    mcu = mcus[0]
    if nl.comps[mcu]["value"] != pm["mcu"]:
        errors.append(f"mcu: schematic {mcu} is {nl.comps[mcu]['value']}, pin map says {pm['mcu']}")
    fp_key = PACKAGE_FOOTPRINT.get(pm["package"])
    if fp_key is None or fp_key not in nl.comps[mcu]["footprint"]:
        errors.append(f"package: pin map {pm['package']} vs footprint {nl.comps[mcu]['footprint']}")
    name_to_pin = {}
    for p, fn, _, _ in nl.pins_of(mcu):
        base = fn.split("-")[0].split("/")[0]
        want = UFQFPN48.get(p)
        if want != base:
            errors.append(f"mcu symbol: pin {p} is '{fn}', DS10314 Table 8 says '{want}'")
        name_to_pin[base] = p
    if len(nl.pins_of(mcu)) != len(UFQFPN48):
        errors.append(f"mcu symbol: {len(nl.pins_of(mcu))} pins in the netlist, package has {len(UFQFPN48)}")

    # -- pin map internal consistency: unique pins/signals, af table, exti lines
    seen_pin, seen_sig, exti = {}, set(), {}
    for p in pm["pins"]:
        sig, pin, fn = p["signal"], p["pin"], p["function"]
        if sig in seen_sig:
            errors.append(f"{sig}: signal listed twice")
        seen_sig.add(sig)
        if pin in seen_pin:
            errors.append(f"{sig}: pin {pin} already used by {seen_pin[pin]}")
        seen_pin[pin] = sig
        if pin not in AF:
            errors.append(f"{sig}: {pin} is not a pin of {pm['package']}")
            continue
        if "package_pin" in p and name_to_pin.get(pin) != str(p["package_pin"]):
            errors.append(f"{sig}: package_pin {p['package_pin']} but {pin} is pin {name_to_pin.get(pin)} "
                          f"of the schematic's {pm['package']}")
        m = re.fullmatch(r"EXTI(\d+)", fn)
        if m:
            line = int(m.group(1))
            if line != int(re.sub(r"^P[A-H]", "", pin)):
                errors.append(f"{sig}: {fn} on {pin}: EXTI line must equal the pin number")
            if line in exti:
                errors.append(f"{sig}: EXTI line {line} shared with {exti[line]} (one port per line)")
            exti[line] = sig
        elif fn == "GPIO":
            if not GPIO_RE.match(pin):
                errors.append(f"{sig}: {pin} is not a GPIO")
        else:
            if fn not in AF[pin]:
                errors.append(f"{sig}: {pin} has no {fn} (DS10314 Table 9: {sorted(AF[pin]) or 'none'})")
            elif p.get("af") is not None and AF[pin][fn] is not None and p["af"] != AF[pin][fn]:
                errors.append(f"{sig}: {fn} on {pin} is AF{AF[pin][fn]}, pin map says af {p['af']}")
    ok(f"pin map: {len(pm['pins'])} pins, functions in DS10314 Table 9, EXTI lines {sorted(exti)} distinct")

    # -- encoders: timer channels 1/2, counter width
    axes = {}
    for axis, e in pm["encoders"].items():
        tim = e["timer"]
        prefix = axis_prefix(pm, axis)
        if prefix is None:
            errors.append(f"encoders.{axis}: no ENC_<{axis[:3].upper()}..>_A/B/Z signals in the pin map")
            continue
        axes[prefix] = axis
        if "counter_bits" in e and TIMER_BITS.get(tim) != e["counter_bits"]:
            errors.append(f"encoders.{axis}: {tim} is a {TIMER_BITS.get(tim)}-bit timer, pin map says "
                          f"{e['counter_bits']} bits")
        if "counts_per_rev" in e and "ppr" in e and e["counts_per_rev"] != 4 * e["ppr"]:
            errors.append(f"encoders.{axis}: counts_per_rev {e['counts_per_rev']} != 4 x ppr {e['ppr']}")
        for ch, want in (("A", 1), ("B", 2)):
            sig = f"ENC_{prefix}_{ch}"
            p = next((q for q in pm["pins"] if q["signal"] == sig), None)
            if p is None:
                errors.append(f"encoders.{axis}: {sig} missing from the pin map")
                continue
            if p["function"] != f"{tim}_CH{want}":
                errors.append(f"{sig}: {p['function']} but encoder mode on {tim} needs {tim}_CH{want} (TI{want})")
    ok("encoders: " + ", ".join(f"{a} on {e['timer']}" for a, e in pm["encoders"].items()))

    # -- uart
    uart = pm["uart"]["peripheral"]
    bridges = nl.by_role("usb-uart")
    bridge = bridges[0] if len(bridges) == 1 else None
    if bridge is None:
        errors.append(f"schematic: expected one part with Role=usb-uart, found {bridges}")
    else:
        family = next((k for k in BRIDGE_MAX_BAUD if nl.comps[bridge]["value"].startswith(k)), None)
        baud = pm["uart"].get("baud")
        if family is None:
            errors.append(f"bridge {nl.comps[bridge]['value']}: unknown baud limit")
        elif isinstance(baud, int) and baud > BRIDGE_MAX_BAUD[family]:
            errors.append(f"uart.baud {baud} exceeds the {family}'s {BRIDGE_MAX_BAUD[family]}")

    hse_hz = pm["clocks"].get("hse_hz")

    # -- wiring of every pin map entry
    mapped_pins = set()
    for p in pm["pins"]:
        sig, pin, fn = p["signal"], p["pin"], p["function"]
        mp = name_to_pin.get(pin)
        if mp is None:
            errors.append(f"{sig}: {pin} not found on the schematic's MCU")
            continue
        mapped_pins.add(pin)
        net = nl.pin_net.get((mcu, mp))
        if net is None:
            errors.append(f"{sig}: {pin} (pin {mp}) is not connected in the schematic")
            continue
        ends, bufs, pulls = follow(nl, mcu, mp)
        target = expected_target(nl, p, axes, bridge)
        if isinstance(target, str):
            errors.append(f"{sig}: {target}")
            continue
        troles, tfn, why = target
        hit = [(r, q, f) for r, q, f in ends if nl.role(r) in troles and (tfn is None or f == tfn)]
        extra = sorted((r, q, f) for r, q, f in ends if (r, q, f) not in hit)
        if not hit:
            got = ", ".join(f"{r}.{f or q}" for r, q, f in sorted(ends)) or "nothing"
            errors.append(f"{sig}: {pin} should reach {why}; reaches {got}")
            continue
        if extra:
            errors.append(f"{sig}: {pin} also reaches " + ", ".join(f"{r}.{f or q}" for r, q, f in extra)
                          + " (short or miswire)")
        r0 = hit[0][0]
        _, vdd = nl.net_of_function(mcu, "VDD")
        hot = sorted({f"{r} to {s}" for r, s, crossed in pulls if not crossed and s not in (vdd, "GND")})
        if hot:
            errors.append(f"{sig}: {pin} is pulled to another supply than the MCU's {vdd}: {', '.join(hot)}")
        if sig.startswith("ENC_"):
            ok_buf = [b for b, entered in bufs if entered in BUFFER_PAIRS.values()]
            if not ok_buf:
                errors.append(f"{sig}: no buffer between the 5 V encoder line and {pin} (level handling)")
            else:
                _, vcc = nl.net_of_function(ok_buf[0], "VCC")
                if vcc != vdd:
                    errors.append(f"{sig}: buffer {ok_buf[0]} runs from {vcc}, the MCU from {vdd}: "
                                  f"its output would not match the MCU's input levels")
            if p.get("pull", "none") == "none" and not ok_buf and not pulls:
                errors.append(f"{sig}: input with no pull and no driver on the MCU side")
        if p.get("active") == "low" and p.get("mode", "input") == "input":
            if p.get("pull") == "down":
                errors.append(f"{sig}: active low with a pull-down: reads pressed when open")
            ext_up = [r for r, s, crossed in pulls if not crossed and s != "GND" and not s.startswith("GND")]
            if p.get("pull") != "up" and not ext_up:
                errors.append(f"{sig}: active low input floats when open (no internal or external pull-up)")
        if nl.role(r0) == "led.status":
            a_net = nl.pin_net.get((r0, pin_of(nl, r0, "A")))
            k_net = nl.pin_net.get((r0, pin_of(nl, r0, "K")))
            on_mcu_side = hit[0][2]
            low = p.get("active", "high") == "low"
            if low and not (on_mcu_side == "K" and a_net and a_net.startswith("+")):
                errors.append(f"{sig}: active low needs the LED's anode on a supply and cathode toward "
                              f"{pin}; schematic has {on_mcu_side} toward {pin} (A on {a_net}, K on {k_net})")
            if not low and not (on_mcu_side == "A" and k_net == "GND"):
                errors.append(f"{sig}: active high needs the LED's anode toward {pin} and cathode on GND; "
                              f"schematic has {on_mcu_side} toward {pin} (A on {a_net}, K on {k_net})")
        if nl.role(r0) == "hse" and hse_hz:
            val = nl.comps[r0]["value"]
            if parse_hz(val) != hse_hz:
                errors.append(f"{sig}: crystal {r0} is {val}, pin map says hse_hz {hse_hz}")
        ok(f"{sig}: {pin} (pin {mp}) -> {why}" + (f" via {','.join(sorted({b for b, _ in bufs}))}" if bufs else ""))

    # -- unmapped wiring: every mcu gpio wired to something must be in the pin map
    for pin, mp in sorted(name_to_pin.items()):
        if not GPIO_RE.match(pin) or pin in mapped_pins:
            continue
        net = nl.pin_net.get((mcu, mp))
        if net is None:
            continue
        ends, _, pulls = follow(nl, mcu, mp)
        if ends or pulls:
            errors.append(f"{pin}: wired in the schematic (net {net}) but not in the pin map")
    ok("unmapped MCU GPIOs are unconnected")

    # -- board rules the firmware relies on without naming them
    errors.extend(board_rules(nl, mcu, bridge))
    ok("board: supplies, USB data pair, encoder/pedal ports, reset and BOOT0")

    # -- every part can be ordered and placed: manufacturer, part number, footprint
    for ref, c in sorted(nl.comps.items()):
        missing = [k for k in ("Manufacturer", "MPN") if not c["fields"].get(k)]
        if not c["footprint"]:
            missing.append("Footprint")
        if missing:
            errors.append(f"{ref} ({c['value']}): no {', '.join(missing)} for the BOM")
    ok(f"BOM: {len(nl.comps)} parts with manufacturer, MPN and footprint")
    return errors, passed


def board_rules(nl: Netlist, mcu: str, bridge) -> list[str]:
    errors = []
    pins = nl.pins_of(mcu)
    vdd = {net for p, fn, _, net in pins if fn in ("VDD", "VBAT")}
    vss = {net for p, fn, _, net in pins if fn.split("/")[0] in ("VSS", "VSSA", "EP")}
    vdda = {net for p, fn, _, net in pins if fn.startswith("VDDA")}
    if len(vdd) != 1 or not nl.is_supply(next(iter(vdd))) or "GND" in vdd:
        errors.append(f"mcu supply: VDD/VBAT pins on {sorted(vdd)}, expected one positive supply net")
    if vss != {"GND"}:
        errors.append(f"mcu supply: VSS/VSSA/EP pins on {sorted(vss)}, expected GND")
    if len(vdda) != 1 or "GND" in vdda or not nl.is_supply(next(iter(vdda))):
        errors.append(f"mcu supply: VDDA on {sorted(vdda)}, expected a filtered positive supply")
    # usb data pair: connector D+ to bridge D+, D- to D-, never crossed
    usb = nl.by_role("usb")
    if len(usb) != 1 or bridge is None:
        errors.append(f"schematic: expected one part with Role=usb and a bridge, found {usb}")
    else:
        for line in ("D+", "D-"):
            conn = {net for p, fn, _, net in nl.pins_of(usb[0]) if fn == line}
            _, br = nl.net_of_function(bridge, line)
            if conn != {br}:
                errors.append(f"usb: connector {line} on {sorted(conn)}, bridge {line} on {br}")
    # encoder and pedal ports: supply and ground pins where the cable expects them
    enc_supply = set()
    for ref in nl.comps:
        role = nl.role(ref)
        if role.startswith("encoder.") or role.startswith("pedal."):
            for p, fn, _, net in nl.pins_of(ref):
                if fn == "GND" and net != "GND":
                    errors.append(f"{ref} ({role}): GND pin on {net}")
                if fn == "+5V":
                    enc_supply.add(net)
                    if not nl.is_supply(net) or net.startswith("GND"):
                        errors.append(f"{ref} ({role}): +5V pin on {net}, not a supply")
    if len(enc_supply) > 1:
        errors.append(f"encoder ports fed from different supplies: {sorted(enc_supply)}")
    # reset reaches the swd header; boot0 is pulled down (boot from flash unless the button is held)
    swd = nl.by_role("swd")
    _, nrst = nl.net_of_function(mcu, "NRST")
    if swd and nl.net_of_function(swd[0], "nRESET")[1] != nrst:
        errors.append(f"swd: header nRESET not on the MCU's NRST ({nrst})")
    bp, boot0 = nl.net_of_function(mcu, "BOOT0")
    _, _, pulls = follow(nl, mcu, bp) if bp else (None, None, [])
    if not any(s == "GND" for _, s, _ in pulls):
        errors.append(f"BOOT0 ({boot0}) has no pull-down: the MCU may start the ROM bootloader")
    return errors


def pin_of(nl: Netlist, ref: str, function: str):
    p, _ = nl.net_of_function(ref, function)
    return p


def parse_hz(value: str):
    m = re.match(r"^\s*([\d.]+)\s*([kKmM]?)[hH]z", value)
    if not m:
        return None
    return round(float(m.group(1)) * {"": 1, "k": 1e3, "K": 1e3, "m": 1e6, "M": 1e6}[m.group(2)])


def expected_target(nl: Netlist, p: dict, axes: dict, bridge):
    """what a pin map entry must be wired to: (roles, pin function or None, description)."""
    sig, fn = p["signal"], p["function"]
    m = re.fullmatch(r"ENC_([A-Z]+)_([ABZ])", sig)
    if m:
        axis = axes.get(m.group(1))
        if axis is None:
            return f"no encoder axis for prefix {m.group(1)}"
        return ({f"encoder.{axis}"}, m.group(2), f"encoder.{axis} connector pin {m.group(2)}")
    m = re.fullmatch(r"(USART\d)_(TX|RX)", fn)
    if m:
        want = "RXD" if m.group(2) == "TX" else "TXD"
        ct = p.get("connects_to")
        if ct and not ct.endswith(want):
            return f"connects_to '{ct}' contradicts {fn} (a {m.group(2)} pin goes to the bridge's {want})"
        return ({"usb-uart"}, want, f"bridge {want} (crossed)")
    m = re.fullmatch(r"PEDAL_([A-Z]+)", sig)
    if m:
        role = f"pedal.{m.group(1).lower()}"
        return ({role}, "SIG", f"{role} connector SIG")
    if sig.startswith("LED_"):
        role = "led." + sig[4:].lower()
        return ({role}, None, f"{role} LED")
    if fn in ("SWDIO", "SWCLK"):
        return ({"swd"}, fn, f"SWD header {fn}")
    if fn in ("RCC_OSC_IN", "RCC_OSC_OUT"):
        return ({"hse"}, "1" if fn.endswith("IN") else "3", "HSE crystal")
    return f"no wiring rule for function {fn} (teach tests/hw/check_netlist.py about it)"


# ---- dev-board wiring table -------------------------------------------------------------------

WIRING_COLUMNS = ["signal", "MCU pin", "BlackPill pin", "to", "connect", "input circuit"]


def load_wiring(path: str) -> list[dict]:
    """the rows of the table whose header is WIRING_COLUMNS, as dicts"""
    try:
        with open(path, encoding="utf-8") as fh:
            lines = [ln.strip() for ln in fh]
    except OSError as e:
        raise InputError(f"wiring {path}: {e}") from e
    head = "| " + " | ".join(WIRING_COLUMNS) + " |"
    if head not in lines:
        raise InputError(f"wiring {path}: no table with the columns {WIRING_COLUMNS}")
    rows = []
    for ln in lines[lines.index(head) + 2:]:
        if not ln.startswith("|"):
            break
        cells = [c.strip() for c in ln.strip("|").split("|")]
        if len(cells) != len(WIRING_COLUMNS):
            raise InputError(f"wiring {path}: row '{ln}' has {len(cells)} cells, expected {len(WIRING_COLUMNS)}")
        rows.append(dict(zip(WIRING_COLUMNS, cells)))
    return rows


def load_devboard(path: str) -> dict:
    try:
        with open(path, encoding="utf-8") as fh:
            board = json.load(fh)
    except (OSError, json.JSONDecodeError) as e:
        raise InputError(f"devboard {path}: {e}") from e
    for key in ("header", "on_board", "wiring"):
        if not isinstance(board.get(key), dict):
            raise InputError(f"devboard {path}: missing object '{key}'")
    return board


def check_wiring(rows: list[dict], pm: dict, board: dict) -> tuple[list[str], list[str]]:
    errors: list[str] = []
    passed: list[str] = []
    axes = {axis_prefix(pm, axis): axis for axis in pm["encoders"]}
    by_sig: dict[str, dict] = {}
    for r in rows:
        if r["signal"] in by_sig:
            errors.append(f"wiring: {r['signal']} has two rows")
        by_sig[r["signal"]] = r
    known = {p["signal"] for p in pm["pins"]}
    for sig in sorted(set(by_sig) - known):
        errors.append(f"wiring: {sig} is not in the pin map")
    for p in pm["pins"]:
        sig, pin = p["signal"], p["pin"]
        r = by_sig.get(sig)
        if r is None:
            errors.append(f"wiring: {sig} ({pin}) missing from the wiring table")
            continue
        if r["MCU pin"] != pin:
            errors.append(f"wiring: {sig} on {r['MCU pin']}, pin map says {pin}")
        n = board["header"].get(pin)
        on_board = board["on_board"].get(pin)
        if n is None and on_board is None:
            errors.append(f"wiring: {sig}: {pin} is neither on the BlackPill header nor used on the module")
        want_cell = f"{n} ({pin})" if n is not None else "on board"
        if r["BlackPill pin"] != want_cell:
            errors.append(f"wiring: {sig}: BlackPill pin '{r['BlackPill pin']}', {pin} is '{want_cell}'")
        if on_board is not None and sig not in on_board.get("allowed", []):
            errors.append(f"wiring: {sig}: {pin} is the module's {on_board['use']}")
        target = expected_target(None, p, axes, None)
        if isinstance(target, str):
            errors.append(f"wiring: {sig}: {target}")
            continue
        roles, fn, why = target
        role, _, got_fn = r["to"].strip("`").partition(":")
        if role not in roles or (fn is not None and got_fn != fn):
            errors.append(f"wiring: {sig}: {pin} wired to {r['to']}, should reach {why}")
            continue
        passed.append(f"wiring: {sig}: {pin} (BlackPill {want_cell}) -> {why}")
    return errors, passed


def count_missed(cases, check_fn) -> int:
    """runs each (name, expected error text, make inputs) case through check_fn, prints whether
    the break was caught, and returns how many were missed"""
    missed = 0
    for name, expect, make_inputs in cases:
        errors, _ = check_fn(*make_inputs())
        caught = [e for e in errors if expect in e]
        if caught:
            print(f"caught   {name}: {caught[0]}")
        else:
            missed += 1
            print(f"MISSED   {name}: expected an error containing '{expect}', got {errors or 'none'}")
    return missed


def wiring_self_test(rows0: list[dict], pm0: dict, board0: dict) -> int:
    """broken wiring tables and pin maps that check_wiring must report; returns the misses"""
    def with_rows(mutate):
        rows = copy.deepcopy(rows0)
        mutate(rows)
        return rows, pm0, board0

    def row(rows, sig):
        return next(r for r in rows if r["signal"] == sig)

    def swap_to(rows, a, b):
        ra, rb = row(rows, a), row(rows, b)
        ra["to"], rb["to"] = rb["to"], ra["to"]

    def moved_pin(pm):
        set_pin(pm, "PEDAL_FLUORO", pin="PB14", package_pin=27)
        return rows0, pm, board0

    def usb_pin(pm):
        set_pin(pm, "PEDAL_FLUORO", pin="PA11", package_pin=32)
        rows = copy.deepcopy(rows0)
        r = row(rows, "PEDAL_FLUORO")
        r["MCU pin"], r["BlackPill pin"] = "PA11", f"{board0['header']['PA11']} (PA11)"
        return rows, pm, board0

    def added_signal(pm):
        pm["pins"].append({"signal": "BUZZER", "pin": "PB14", "function": "GPIO"})
        return rows0, pm, board0

    cases = [
        ("uart tx/rx not crossed", "UART_TX", lambda: with_rows(lambda rs: swap_to(rs, "UART_TX", "UART_RX"))),
        ("encoder A and B swapped", "ENC_INS_A", lambda: with_rows(lambda rs: swap_to(rs, "ENC_INS_A", "ENC_INS_B"))),
        ("encoder on the other axis", "ENC_TW_Z",
         lambda: with_rows(lambda rs: row(rs, "ENC_TW_Z").__setitem__("to", "encoder.insertion:Z"))),
        ("a signal missing from the table", "missing",
         lambda: with_rows(lambda rs: rs.remove(row(rs, "PEDAL_CONTRAST")))),
        ("a row twice", "two rows", lambda: with_rows(lambda rs: rs.append(dict(row(rs, "LED_STATUS"))))),
        ("wrong header pin", "BlackPill pin",
         lambda: with_rows(lambda rs: row(rs, "ENC_INS_B").__setitem__("BlackPill pin", "12 (PB4)"))),
        ("pin map moved a signal, table stale", "PEDAL_FLUORO", lambda: moved_pin(copy.deepcopy(pm0))),
        ("signal on the module's USB pin", "USB", lambda: usb_pin(copy.deepcopy(pm0))),
        ("pin map signal the table lacks", "BUZZER", lambda: added_signal(copy.deepcopy(pm0))),
    ]
    errs, _ = check_wiring(rows0, pm0, board0)
    if errs:
        print("wiring self-test: the unmodified table already fails:\n  " + "\n  ".join(errs))
        return len(cases)
    missed = count_missed(cases, check_wiring)
    print(f"wiring self-test: {len(cases) - missed}/{len(cases)} faults caught")
    return missed


# ---- self-test: broken inputs must be caught --------------------------------------------------

def set_pin(pm, sig, **kw):
    for p in pm["pins"]:
        if p["signal"] == sig:
            p.update(kw)
            return pm
    raise KeyError(sig)


def move_node(nl: Netlist, ref: str, function: str, new_net: str):
    p, old = nl.net_of_function(ref, function)
    nl.nets[old] = [n for n in nl.nets[old] if not (n[0] == ref and n[1] == p)]
    nl.nets.setdefault(new_net, []).append((ref, p, function, "x"))
    nl.pin_net[(ref, p)] = new_net


def merge_nets(nl: Netlist, a: str, b: str):
    for n in nl.nets.pop(b):
        nl.nets[a].append(n)
        nl.pin_net[(n[0], n[1])] = a


def self_test(nl0: Netlist, pm0: dict) -> int:
    mcu = nl0.by_role("mcu")[0]
    bridge = nl0.by_role("usb-uart")[0]
    cases = []

    def pm_case(name, expect, mutate):
        cases.append((name, expect, lambda: (nl0, mutate(copy.deepcopy(pm0)))))

    def nl_case(name, expect, mutate):
        def run():
            nl = copy.deepcopy(nl0)
            mutate(nl)
            return nl, pm0
        cases.append((name, expect, run))

    tx = next(p for p in pm0["pins"] if p["function"].endswith("_TX"))
    rx = next(p for p in pm0["pins"] if p["function"].endswith("_RX"))

    def swap_uart(pm):
        set_pin(pm, tx["signal"], pin=rx["pin"], package_pin=rx.get("package_pin"))
        return set_pin(pm, rx["signal"], pin=tx["pin"], package_pin=tx.get("package_pin"))
    pm_case("uart tx/rx swapped in the pin map", tx["signal"], swap_uart)
    pm_case("encoder A on a pin without its timer", "ENC_INS_A",
            lambda pm: set_pin(pm, "ENC_INS_A", pin="PA2", package_pin=12))
    pm_case("encoder A on channel 3", "TI1", lambda pm: set_pin(pm, "ENC_INS_A", function="TIM2_CH3"))
    pm_case("pedal moved to an unwired pin", "reaches nothing",
            lambda pm: set_pin(pm, "PEDAL_FLUORO", pin="PB14", package_pin=27))
    pm_case("two signals on one pin", "already used",
            lambda pm: set_pin(pm, "PEDAL_FLUORO", pin="PB13", package_pin=26))
    pm_case("led polarity flipped", "active high", lambda pm: set_pin(pm, "LED_STATUS", active="high"))
    pm_case("package pin number wrong", "package_pin", lambda pm: set_pin(pm, "ENC_INS_A", package_pin=37))
    pm_case("hse frequency differs from the crystal", "hse_hz",
            lambda pm: (pm["clocks"].__setitem__("hse_hz", 8_000_000), pm)[1])
    pm_case("encoder on a 16-bit timer claimed 32-bit", "16-bit",
            lambda pm: (pm["encoders"]["insertion"].__setitem__("timer", "TIM3"), pm)[1])
    pm_case("two index pulses on one EXTI line", "EXTI line",
            lambda pm: set_pin(pm, "ENC_TW_Z", pin="PA0", function="EXTI0", package_pin=10))
    pm_case("a signal the board does not wire", "BUZZER",
            lambda pm: (pm["pins"].append({"signal": "BUZZER", "pin": "PB14", "function": "GPIO"}), pm)[1])
    pm_case("pedal pull-down on an active low input", "pull-down",
            lambda pm: set_pin(pm, "PEDAL_CONTRAST", pull="down"))
    pm_case("baud above the bridge's limit", "exceeds",
            lambda pm: (pm["uart"].__setitem__("baud", 6_000_000), pm)[1])

    def straight_uart(nl):
        _, n_tx = nl.net_of_function(bridge, "TXD")
        _, n_rx = nl.net_of_function(bridge, "RXD")
        move_node(nl, bridge, "TXD", n_rx)
        move_node(nl, bridge, "RXD", n_tx)
    nl_case("bridge TXD/RXD not crossed", "UART", straight_uart)

    def no_buffer(nl):
        pa = {fn: p for p, fn, _, _ in nl.pins_of(mcu)}["PA15"]
        net = nl.pin_net[(mcu, pa)]
        buf = next(r for r, _, fn, _ in nl.nets[net] if is_buffer(nl, r))
        move_node(nl, buf, "1Y", net + "_cut")
        raw = next(n for n in nl.nets if n.endswith("INS_A_RAW"))
        merge_nets(nl, raw, net)
    nl_case("encoder line wired straight to the MCU", "buffer", no_buffer)

    def short_ab(nl):
        a = nl.pin_net[(mcu, {fn: p for p, fn, _, _ in nl.pins_of(mcu)}["PA15"])]
        b = nl.pin_net[(mcu, {fn: p for p, fn, _, _ in nl.pins_of(mcu)}["PB3"])]
        merge_nets(nl, a, b)
    nl_case("encoder A shorted to B", "short", short_ab)

    def extra_wire(nl):
        # PB14 to the SWD header's spare SWO pin: wired, but unknown to the firmware
        p = {fn: q for q, fn, _, _ in nl.pins_of(mcu)}["PB14"]
        swd = nl.by_role("swd")[0]
        nl.nets["SPARE"] = [(mcu, p, "PB14", "bidirectional"), (swd, "6", "SWO", "passive")]
        nl.pin_net[(mcu, p)] = "SPARE"
        nl.pin_net[(swd, "6")] = "SPARE"
    nl_case("an MCU pin wired that the firmware does not know", "not in the pin map", extra_wire)

    def wrong_symbol_pin(nl):
        for net, nodes in nl.nets.items():
            nl.nets[net] = [(r, "37" if (r == mcu and p == "38") else ("38" if (r == mcu and p == "37") else p), f, t)
                            for r, p, f, t in nodes]
        nl.pin_net = {(r, p): net for net, nodes in nl.nets.items() for r, p, _, _ in nodes}
    nl_case("mcu symbol pin numbers swapped", "Table 8", wrong_symbol_pin)

    def usb_swapped(nl):
        usb = nl.by_role("usb")[0]
        _, dp = nl.net_of_function(bridge, "D+")
        _, dm = nl.net_of_function(bridge, "D-")
        move_node(nl, bridge, "D+", dm)
        move_node(nl, bridge, "D-", dp)
    nl_case("usb D+/D- swapped at the bridge", "usb:", usb_swapped)

    def boot0_floating(nl):
        bp, net = nl.net_of_function(mcu, "BOOT0")
        r = next(r for r, _, _, _ in nl.nets[net] if is_resistor(nl, r))
        nl.nets[net] = [n for n in nl.nets[net] if n[0] != r]
        del nl.pin_net[(r, "1")]
        del nl.pin_net[(r, "2")]
        for k in list(nl.nets):
            nl.nets[k] = [n for n in nl.nets[k] if n[0] != r]
    nl_case("BOOT0 pull-down missing", "BOOT0", boot0_floating)

    def enc_gnd_open(nl):
        j = nl.by_role("encoder.twist")[0]
        move_node(nl, j, "GND", "ENC_TW_GND_OPEN")
    nl_case("encoder port ground pin not on GND", "GND pin", enc_gnd_open)

    def no_mpn(nl):
        nl.comps["C1"]["fields"]["MPN"] = ""
    nl_case("a part without a part number", "C1", no_mpn)

    errs, _ = check(nl0, pm0)
    if errs:
        print("self-test: the unmodified inputs already fail:\n  " + "\n  ".join(errs))
        return 1
    failed = count_missed(cases, check)
    # bad input must be a clear error, not a crash
    for name, bad, expect in (("pin without 'pin'", {"signal": "X", "function": "GPIO"}, "pins[0]: missing"),
                              ("package_pin not an int", {"signal": "X", "pin": "PA0", "function": "GPIO",
                                                          "package_pin": "10"}, "package_pin")):
        pm = copy.deepcopy(pm0)
        pm["pins"] = [bad]
        try:
            validate_pinmap(pm)
            failed += 1
            print(f"MISSED   {name}: accepted")
        except InputError as e:
            ok = expect in str(e)
            failed += 0 if ok else 1
            print(f"{'caught  ' if ok else 'MISSED  '} {name}: {e}")
    print(f"self-test: {len(cases) + 2 - failed}/{len(cases) + 2} faults caught")
    return 1 if failed else 0


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--netlist", help="KiCad XML netlist of the PCB")
    ap.add_argument("--pinmap", required=True)
    ap.add_argument("--wiring", help="dev-board wiring table (hw-schematics/docs/devboard-wiring.md)")
    ap.add_argument("--devboard", help="dev-board description (hw-schematics/devboard.json), with --wiring")
    ap.add_argument("--self-test", action="store_true")
    ap.add_argument("--skip-missing-pinmap", action="store_true",
                    help="exit 77 (ctest: skipped) when the pin map file does not exist yet")
    a = ap.parse_args(argv)
    if not a.netlist and not a.wiring:
        ap.error("give --netlist, --wiring, or both")
    if bool(a.wiring) != bool(a.devboard):
        ap.error("--wiring and --devboard go together")
    if a.skip_missing_pinmap and not os.path.exists(a.pinmap):
        print(f"skipped: no pin map at {a.pinmap} (the firmware's board folder is not in this tree)")
        return 77
    try:
        nl = Netlist.load(a.netlist) if a.netlist else None
        pm = load_pinmap(a.pinmap)
        rows = load_wiring(a.wiring) if a.wiring else None
        board = load_devboard(a.devboard) if a.devboard else None
    except InputError as e:
        print(f"error: {e}")
        return 2
    if a.self_test:
        rc = self_test(nl, pm) if nl is not None else 0
        if rows is not None and wiring_self_test(rows, pm, board) != 0:
            rc = 1
        return rc
    errors, passed = [], []
    if nl is not None:
        e, ok = check(nl, pm)
        errors += e
        passed += ok
    if rows is not None:
        e, ok = check_wiring(rows, pm, board)
        errors += e
        passed += ok
    for msg in passed:
        print(f"ok    {msg}")
    for msg in errors:
        print(f"FAIL  {msg}")
    checked = " and ".join(x for x in (a.netlist, a.wiring) if x)
    print(f"{pm.get('board', '?')} vs {checked}: {len(errors)} fault(s)")
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
