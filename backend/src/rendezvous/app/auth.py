"""Bearer-token roles: operator (all), observer and science (read only), ingest (sensor input).

Tokens come from settings (env `RENDEZVOUS_<ROLE>_TOKEN` or config); any that is
unset is generated at start-up and printed. Missing or unknown token: 401;
known token without the role: 403. Comparison is constant-time.
"""

from __future__ import annotations

import hmac
import secrets
from collections.abc import Awaitable, Callable
from typing import Annotated, Any

from fastapi import Depends, HTTPException, Request, status

ROLES = ("operator", "observer", "science", "ingest")
READ_ROLES = frozenset({"operator", "observer", "science"})
INGEST_ROLES = frozenset({"operator", "ingest"})
OPERATOR = frozenset({"operator"})


class Tokens:
    def __init__(self, given: dict[str, str | None]) -> None:
        self.generated: list[str] = []
        self.by_role: dict[str, str] = {}
        for role in ROLES:
            tok = given.get(role)
            if not tok:
                tok = secrets.token_urlsafe(18)
                self.generated.append(role)
            self.by_role[role] = tok
        if len(set(self.by_role.values())) != len(ROLES):
            raise ValueError("every role needs its own token")

    @classmethod
    def from_settings(cls, auth: Any) -> Tokens:
        return cls({r: getattr(auth, f"{r}_token") for r in ROLES})

    def role_of(self, token: str | None) -> str | None:
        if not token:
            return None
        found = None
        for role, tok in self.by_role.items():
            if hmac.compare_digest(tok.encode(), token.encode()):
                found = role
        return found


def bearer_value(header: str) -> str | None:
    """The token of an `Authorization: Bearer <token>` header value, else None."""
    scheme, _, value = header.partition(" ")
    return value.strip() if scheme.lower() == "bearer" and value.strip() else None


def bearer(request: Request) -> str | None:
    return bearer_value(request.headers.get("authorization", ""))


def require(roles: frozenset[str]) -> Callable[[Request], Awaitable[str]]:
    """A FastAPI dependency that returns the caller's role or raises 401/403.

    A coroutine although it awaits nothing: FastAPI runs a plain function dependency in its thread pool, a thread
    hop on every request (a tenth of the event loop's time under an ingest burst)."""

    async def dep(request: Request) -> str:
        tokens: Tokens = request.app.state.tokens
        role = tokens.role_of(bearer(request))
        if role is None:
            raise HTTPException(
                status.HTTP_401_UNAUTHORIZED, "missing or invalid bearer token", headers={"WWW-Authenticate": "Bearer"}
            )
        if role not in roles:
            raise HTTPException(status.HTTP_403_FORBIDDEN, f"role {role!r} may not do this")
        return role

    return dep


ReadRole = Annotated[str, Depends(require(READ_ROLES))]
IngestRole = Annotated[str, Depends(require(INGEST_ROLES))]
OperatorRole = Annotated[str, Depends(require(OPERATOR))]
AnyRole = Annotated[str, Depends(require(frozenset(ROLES)))]
