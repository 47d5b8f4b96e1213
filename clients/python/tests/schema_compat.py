"""Compares the client's typed dictionaries with the OpenAPI document's schemas.

``model_errors(doc, models)`` checks every attribute of ``models`` named
after a schema of ``components.schemas`` (a TypedDict class, or an alias:
a ``Literal`` enumeration or a ``Union``). For a TypedDict, every declared
field must be a property of the schema with a compatible type, and its
required keys must be the schema's ``required`` list. Unions pair up with
``oneOf`` alternatives (TypedDicts by their ``type`` literal or by name),
``Optional`` with a nullable schema, ``Literal`` with an ``enum`` of the same
values, ``List`` with ``array``. Every TypedDict of ``models`` must be
reached. ``route_errors(doc, routes)`` checks the routes the clients call:
each success status documented, with the route's model as its JSON body
(none for 204 and 304, which carry no body).
"""

from types import ModuleType
from typing import Any, Dict, List, Optional, Set, Tuple, Union

from typing_extensions import Literal, get_args, get_origin, get_type_hints, is_typeddict

Schema = Dict[str, Any]
_PRIMITIVES = {str: "string", int: "integer", float: "number", bool: "boolean"}
_REF = "#/components/schemas/"
_CONSTRAINING = {"type", "$ref", "oneOf", "allOf", "properties", "enum", "items"}
_NO_BODY = {204, 304}  # RFC 9110: these answers have no content


class Checker:
    """A document's schemas; ``checked`` records every TypedDict compared with one."""

    def __init__(self, doc: Schema) -> None:
        self.schemas: Dict[str, Schema] = doc["components"]["schemas"]
        self.checked: Set[type] = set()

    # --- schemas ------------------------------------------------------------

    def resolve(self, schema: Schema) -> Tuple[Optional[str], Schema]:
        """A ``$ref`` followed (with the name it had), ``allOf`` merged into one object."""
        name = None
        if "$ref" in schema:
            name = schema["$ref"][len(_REF):]
            schema = self.schemas[name]
        if "allOf" in schema:
            merged: Schema = {"type": "object", "properties": {}, "required": []}
            for part in schema["allOf"]:
                _, part = self.resolve(part)
                merged["properties"].update(part.get("properties", {}))
                merged["required"] += part.get("required", [])
            schema = merged
        return name, schema

    def alternatives(self, schema: Schema) -> Tuple[bool, List[Schema]]:
        """Whether the schema admits null, and what else it admits: ``oneOf`` alternatives
        (a ``$ref`` to another ``oneOf`` expanded, as ``typing`` flattens nested unions)."""
        if "$ref" in schema:
            _, target = self.resolve(schema)
            return self.alternatives(target) if _is_union(target) else (False, [schema])
        if "allOf" in schema or "properties" in schema:
            return False, [schema]
        if "oneOf" in schema:
            nullable = False
            others: List[Schema] = []
            for alt in schema["oneOf"]:
                alt_nullable, alt_others = (True, []) if alt == {"type": "null"} else self.alternatives(alt)
                nullable = nullable or alt_nullable
                others += alt_others
            return nullable, others
        types = schema.get("type")
        if isinstance(types, list):
            others = [dict(schema, type=kind) for kind in types if kind != "null"]
            return "null" in types, others
        return False, [schema]

    # --- annotations against schemas ----------------------------------------

    def compare(self, annotation: Any, schema: Schema, where: str) -> List[str]:
        """What does not match between an annotation and a schema (``[]``: compatible)."""
        if not _CONSTRAINING.intersection(schema):
            return []  # `{}` (maybe with a description) accepts anything
        name, target = self.resolve(schema)
        if is_typeddict(annotation):
            if name is not None and name != annotation.__name__:
                return [f"{where}: {annotation.__name__} stands for schema {name}"]
            return self.check_object(annotation, target, name or annotation.__name__)
        if name is not None:
            return self.compare(annotation, target, where if where == name else f"{where} ({name})")
        nullable, schema_alts = self.alternatives(target)
        optional, annotation_alts = _alternatives(annotation)
        if nullable != optional:
            schema_says, model_says = "admits" if nullable else "refuses", "does" if optional else "does not"
            return [f"{where}: schema {schema_says} null, the model {model_says}"]
        if len(schema_alts) == 1 and len(annotation_alts) == 1:
            return self.compare_one(annotation_alts[0], schema_alts[0], where)
        return self.pair(annotation_alts, schema_alts, where)

    def pair(self, annotation_alts: List[Any], schema_alts: List[Schema], where: str) -> List[str]:
        """Union against oneOf: each side's alternatives must each match one of the other's."""
        errors = []
        for annotation in annotation_alts:
            tag = _tag(annotation)
            named = [alt for alt in schema_alts if _named(annotation, alt)]
            if tag is not None:
                alts = [alt for alt in schema_alts if self.tag(alt) == tag]
                if len(alts) != 1:
                    errors.append(f"{where}: no alternative of type {tag} for {annotation.__name__}")
                else:
                    errors += self.compare(annotation, alts[0], f"{where}[{tag[0]}]")
            elif named:  # the alternative of its name: its own mismatches, not "matches none"
                errors += self.compare(annotation, named[0], where)
            elif not any(not self.compare(annotation, alt, where) for alt in schema_alts):
                errors.append(f"{where}: {_name(annotation)} matches no alternative of the schema")
        for alt in schema_alts:
            if not any(self.fits(annotation, alt) for annotation in annotation_alts):
                errors.append(f"{where}: schema alternative {self.describe(alt)} is not in the model")
        return errors

    def fits(self, annotation: Any, alt: Schema) -> bool:
        tag = _tag(annotation)
        if tag is not None:
            return self.tag(alt) == tag
        return _named(annotation, alt) or not self.compare(annotation, alt, "")

    def tag(self, schema: Schema) -> Optional[Tuple[Any, ...]]:
        """The values of an object alternative's ``type`` property, if it has one."""
        _, target = self.resolve(schema)
        enum = target.get("properties", {}).get("type", {}).get("enum")
        return tuple(enum) if enum else None

    def describe(self, schema: Schema) -> str:
        return schema.get("$ref", "").replace(_REF, "") or str(self.tag(schema) or schema.get("type"))

    def compare_one(self, annotation: Any, schema: Schema, where: str) -> List[str]:
        if "$ref" in schema or "allOf" in schema:
            return self.compare(annotation, schema, where)
        origin = get_origin(annotation)
        kind = schema.get("type")
        if origin is Literal:
            values = list(get_args(annotation))
            if _typed(values) != _typed(schema.get("enum", [])):
                return [f"{where}: model values {values} != schema enum {schema.get('enum')}"]
            return []
        if origin is list:
            if kind != "array":
                return [f"{where}: model List, schema {kind}"]
            return self.compare(get_args(annotation)[0], schema.get("items", {}), f"{where}[]")
        if origin is dict:
            return [] if kind == "object" and "properties" not in schema else [f"{where}: model Dict, schema {kind}"]
        if annotation is Any:
            return [f"{where}: model Any, schema {kind}"]
        if is_typeddict(annotation):
            return self.compare(annotation, schema, where)
        expected = _PRIMITIVES.get(annotation)
        if expected is None or expected != kind:
            return [f"{where}: model {_name(annotation)}, schema {kind}"]
        return []

    # --- objects ------------------------------------------------------------

    def check_object(self, model: type, schema: Schema, name: str) -> List[str]:
        """A TypedDict against an object schema (``model_errors`` drops the repeats)."""
        errors = []
        properties = schema.get("properties", {})
        hints = get_type_hints(model)
        for field, annotation in hints.items():
            if field not in properties:
                errors.append(f"{model.__name__}.{field}: not a property of schema {name}")
            else:
                errors += self.compare(annotation, properties[field], f"{model.__name__}.{field}")
        required = set(schema.get("required", []))
        model_required = set(model.__required_keys__)  # type: ignore[attr-defined]
        for field in sorted(required - model_required):
            errors.append(f"{model.__name__}.{field}: required by schema {name}, not by the model")
        for field in sorted(model_required - required):
            errors.append(f"{model.__name__}.{field}: required by the model, optional in schema {name}")
        self.checked.add(model)
        return errors


def model_errors(doc: Schema, models: ModuleType) -> List[str]:
    """Every mismatch between ``models`` and the document."""
    checker = Checker(doc)
    errors = []
    for name in checker.schemas:
        if hasattr(models, name):
            errors += checker.compare(getattr(models, name), {"$ref": _REF + name}, name)
    for value in vars(models).values():
        if is_typeddict(value) and value.__module__ == models.__name__ and value not in checker.checked:
            errors.append(f"{value.__name__}: no schema of the document describes it")
    return sorted(set(errors))


def route_errors(doc: Schema, routes: Any) -> List[str]:
    """Every route the clients call must be in the document, with its success statuses and models."""
    errors = []
    for route in routes:
        operation = doc["paths"].get(route.template, {}).get(route.method.lower())
        if operation is None:
            errors.append(f"{route.method} {route.template}: not in the document")
            continue
        for status in route.ok:
            answer = operation["responses"].get(str(status))
            if answer is None:
                errors.append(f"{route.method} {route.template}: {status} is not a documented answer")
                continue
            ref = answer.get("content", {}).get("application/json", {}).get("schema", {}).get("$ref")
            documented = ref[len(_REF):] if ref else None
            client = route.returns.__name__ if route.returns and status not in _NO_BODY else None
            if documented != client:
                errors.append(f"{route.method} {route.template} {status}: document says {documented}, client {client}")
    return errors


def _alternatives(annotation: Any) -> Tuple[bool, List[Any]]:
    if get_origin(annotation) is Union:
        args = get_args(annotation)
        return type(None) in args, [arg for arg in args if arg is not type(None)]
    return False, [annotation]


def _is_union(schema: Schema) -> bool:
    return "oneOf" in schema and "properties" not in schema


def _tag(annotation: Any) -> Optional[Tuple[Any, ...]]:
    """The ``type`` literal of a TypedDict that has one (a tagged union member)."""
    if not is_typeddict(annotation):
        return None
    kind = get_type_hints(annotation).get("type")
    return get_args(kind) if get_origin(kind) is Literal else None


def _named(annotation: Any, schema: Schema) -> bool:
    """Whether ``schema`` is a ``$ref`` to the schema a TypedDict is named after."""
    return is_typeddict(annotation) and schema.get("$ref") == _REF + annotation.__name__


def _typed(values: List[Any]) -> List[Tuple[str, str]]:
    """Enumeration values comparable across types (0 is not False, 1 is not "1")."""
    return sorted((type(value).__name__, str(value)) for value in values)


def _name(annotation: Any) -> str:
    return getattr(annotation, "__name__", None) or str(annotation)
