from http import HTTPStatus
from typing import Any
from urllib.parse import quote
from uuid import UUID

import httpx

from ... import errors
from ...client import AuthenticatedClient, Client
from ...models.migrate_request import MigrateRequest
from ...models.migration_view import MigrationView
from ...models.problem import Problem
from ...types import UNSET, Response, Unset


def _get_kwargs(
    id: UUID,
    *,
    body: MigrateRequest,
    if_match: str | Unset = UNSET,
) -> dict[str, Any]:
    headers: dict[str, Any] = {}
    if not isinstance(if_match, Unset):
        headers["If-Match"] = if_match

    _kwargs: dict[str, Any] = {
        "method": "post",
        "url": "/v1/sessions/{id}/migrate".format(
            id=quote(str(id), safe=""),
        ),
    }

    _kwargs["json"] = body.to_dict()

    headers["Content-Type"] = "application/json"

    _kwargs["headers"] = headers
    return _kwargs


def _parse_response(
    *, client: AuthenticatedClient | Client, response: httpx.Response
) -> MigrationView | Problem | None:
    if response.status_code == 200:
        response_200 = MigrationView.from_dict(response.json())

        return response_200

    if response.status_code == 400:
        response_400 = Problem.from_dict(response.json())

        return response_400

    if response.status_code == 401:
        response_401 = Problem.from_dict(response.json())

        return response_401

    if response.status_code == 403:
        response_403 = Problem.from_dict(response.json())

        return response_403

    if response.status_code == 404:
        response_404 = Problem.from_dict(response.json())

        return response_404

    if response.status_code == 405:
        response_405 = Problem.from_dict(response.json())

        return response_405

    if response.status_code == 409:
        response_409 = Problem.from_dict(response.json())

        return response_409

    if response.status_code == 412:
        response_412 = Problem.from_dict(response.json())

        return response_412

    if response.status_code == 413:
        response_413 = Problem.from_dict(response.json())

        return response_413

    if response.status_code == 414:
        response_414 = Problem.from_dict(response.json())

        return response_414

    if response.status_code == 415:
        response_415 = Problem.from_dict(response.json())

        return response_415

    if response.status_code == 422:
        response_422 = Problem.from_dict(response.json())

        return response_422

    if response.status_code == 431:
        response_431 = Problem.from_dict(response.json())

        return response_431

    if response.status_code == 500:
        response_500 = Problem.from_dict(response.json())

        return response_500

    if response.status_code == 503:
        response_503 = Problem.from_dict(response.json())

        return response_503

    if response.status_code == 507:
        response_507 = Problem.from_dict(response.json())

        return response_507

    if client.raise_on_unexpected_status:
        raise errors.UnexpectedStatus(response.status_code, response.content)
    else:
        return None


def _build_response(
    *, client: AuthenticatedClient | Client, response: httpx.Response
) -> Response[MigrationView | Problem]:
    return Response(
        status_code=HTTPStatus(response.status_code),
        content=response.content,
        headers=response.headers,
        parsed=_parse_response(client=client, response=response),
    )


def sync_detailed(
    id: UUID,
    *,
    client: AuthenticatedClient,
    body: MigrateRequest,
    if_match: str | Unset = UNSET,
) -> Response[MigrationView | Problem]:
    """Moves the session onto `revision` of its framework as one event of its log ("framework
    revised r1 → r2", with the decision it leads to and a change explanation of the move, before
    on the old revision and after on the new). Arguments the revision no longer has are
    deactivated and named in the event. A state that cannot be carried (a preference on a
    removed option, an added argument the revision declares differently, …) is a 422 naming why,
    and nothing changes; a feature of an interaction is a 409 (its features move together).
    Migrating onto the revision the session runs on writes nothing (200, `migrated: false`).
    With `If-Match: "<version>"`, only if the session is still at that version.

     With API keys on, needs a key of role `admin` or above.

    Args:
        id (UUID):
        if_match (str | Unset):
        body (MigrateRequest): Body of `POST /v1/sessions/{id}/migrate`. Example: {'actor':
            'nurse-station-3', 'revision': 1}.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[MigrationView | Problem]
    """

    kwargs = _get_kwargs(
        id=id,
        body=body,
        if_match=if_match,
    )

    response = client.get_httpx_client().request(
        **kwargs,
    )

    return _build_response(client=client, response=response)


def sync(
    id: UUID,
    *,
    client: AuthenticatedClient,
    body: MigrateRequest,
    if_match: str | Unset = UNSET,
) -> MigrationView | Problem | None:
    """Moves the session onto `revision` of its framework as one event of its log ("framework
    revised r1 → r2", with the decision it leads to and a change explanation of the move, before
    on the old revision and after on the new). Arguments the revision no longer has are
    deactivated and named in the event. A state that cannot be carried (a preference on a
    removed option, an added argument the revision declares differently, …) is a 422 naming why,
    and nothing changes; a feature of an interaction is a 409 (its features move together).
    Migrating onto the revision the session runs on writes nothing (200, `migrated: false`).
    With `If-Match: "<version>"`, only if the session is still at that version.

     With API keys on, needs a key of role `admin` or above.

    Args:
        id (UUID):
        if_match (str | Unset):
        body (MigrateRequest): Body of `POST /v1/sessions/{id}/migrate`. Example: {'actor':
            'nurse-station-3', 'revision': 1}.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        MigrationView | Problem
    """

    return sync_detailed(
        id=id,
        client=client,
        body=body,
        if_match=if_match,
    ).parsed


async def asyncio_detailed(
    id: UUID,
    *,
    client: AuthenticatedClient,
    body: MigrateRequest,
    if_match: str | Unset = UNSET,
) -> Response[MigrationView | Problem]:
    """Moves the session onto `revision` of its framework as one event of its log ("framework
    revised r1 → r2", with the decision it leads to and a change explanation of the move, before
    on the old revision and after on the new). Arguments the revision no longer has are
    deactivated and named in the event. A state that cannot be carried (a preference on a
    removed option, an added argument the revision declares differently, …) is a 422 naming why,
    and nothing changes; a feature of an interaction is a 409 (its features move together).
    Migrating onto the revision the session runs on writes nothing (200, `migrated: false`).
    With `If-Match: "<version>"`, only if the session is still at that version.

     With API keys on, needs a key of role `admin` or above.

    Args:
        id (UUID):
        if_match (str | Unset):
        body (MigrateRequest): Body of `POST /v1/sessions/{id}/migrate`. Example: {'actor':
            'nurse-station-3', 'revision': 1}.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[MigrationView | Problem]
    """

    kwargs = _get_kwargs(
        id=id,
        body=body,
        if_match=if_match,
    )

    response = await client.get_async_httpx_client().request(**kwargs)

    return _build_response(client=client, response=response)


async def asyncio(
    id: UUID,
    *,
    client: AuthenticatedClient,
    body: MigrateRequest,
    if_match: str | Unset = UNSET,
) -> MigrationView | Problem | None:
    """Moves the session onto `revision` of its framework as one event of its log ("framework
    revised r1 → r2", with the decision it leads to and a change explanation of the move, before
    on the old revision and after on the new). Arguments the revision no longer has are
    deactivated and named in the event. A state that cannot be carried (a preference on a
    removed option, an added argument the revision declares differently, …) is a 422 naming why,
    and nothing changes; a feature of an interaction is a 409 (its features move together).
    Migrating onto the revision the session runs on writes nothing (200, `migrated: false`).
    With `If-Match: "<version>"`, only if the session is still at that version.

     With API keys on, needs a key of role `admin` or above.

    Args:
        id (UUID):
        if_match (str | Unset):
        body (MigrateRequest): Body of `POST /v1/sessions/{id}/migrate`. Example: {'actor':
            'nurse-station-3', 'revision': 1}.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        MigrationView | Problem
    """

    return (
        await asyncio_detailed(
            id=id,
            client=client,
            body=body,
            if_match=if_match,
        )
    ).parsed
