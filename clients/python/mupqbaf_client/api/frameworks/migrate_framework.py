from http import HTTPStatus
from typing import Any
from urllib.parse import quote

import httpx

from ... import errors
from ...client import AuthenticatedClient, Client
from ...models.migrate_batch_request import MigrateBatchRequest
from ...models.migration_batch_view import MigrationBatchView
from ...models.problem import Problem
from ...types import Response


def _get_kwargs(
    id: str,
    *,
    body: MigrateBatchRequest,
) -> dict[str, Any]:
    headers: dict[str, Any] = {}

    _kwargs: dict[str, Any] = {
        "method": "post",
        "url": "/v1/frameworks/{id}/migrate".format(
            id=quote(str(id), safe=""),
        ),
    }

    _kwargs["json"] = body.to_dict()

    headers["Content-Type"] = "application/json"

    _kwargs["headers"] = headers
    return _kwargs


def _parse_response(
    *, client: AuthenticatedClient | Client, response: httpx.Response
) -> MigrationBatchView | Problem | None:
    if response.status_code == 200:
        response_200 = MigrationBatchView.from_dict(response.json())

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
) -> Response[MigrationBatchView | Problem]:
    return Response(
        status_code=HTTPStatus(response.status_code),
        content=response.content,
        headers=response.headers,
        parsed=_parse_response(client=client, response=response),
    )


def sync_detailed(
    id: str,
    *,
    client: AuthenticatedClient,
    body: MigrateBatchRequest,
) -> Response[MigrationBatchView | Problem]:
    """Moves one bounded batch of the framework's sessions running on revision `from` (optionally
    only those with the given labels) onto `to`, each as its own audited event (as
    `POST /v1/sessions/{id}/migrate`). Idempotent: moved sessions no longer run on `from`; give
    `next` as `cursor` for the next batch (it passes the refused ones), until it is null.

     With API keys on, needs a key of role `admin` or above.

    Args:
        id (str):
        body (MigrateBatchRequest): Body of `POST /v1/frameworks/{id}/migrate`: one bounded batch.
            Example: {'from': 1, 'label': ['room=3B'], 'limit': 100, 'to': 1}.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[MigrationBatchView | Problem]
    """

    kwargs = _get_kwargs(
        id=id,
        body=body,
    )

    response = client.get_httpx_client().request(
        **kwargs,
    )

    return _build_response(client=client, response=response)


def sync(
    id: str,
    *,
    client: AuthenticatedClient,
    body: MigrateBatchRequest,
) -> MigrationBatchView | Problem | None:
    """Moves one bounded batch of the framework's sessions running on revision `from` (optionally
    only those with the given labels) onto `to`, each as its own audited event (as
    `POST /v1/sessions/{id}/migrate`). Idempotent: moved sessions no longer run on `from`; give
    `next` as `cursor` for the next batch (it passes the refused ones), until it is null.

     With API keys on, needs a key of role `admin` or above.

    Args:
        id (str):
        body (MigrateBatchRequest): Body of `POST /v1/frameworks/{id}/migrate`: one bounded batch.
            Example: {'from': 1, 'label': ['room=3B'], 'limit': 100, 'to': 1}.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        MigrationBatchView | Problem
    """

    return sync_detailed(
        id=id,
        client=client,
        body=body,
    ).parsed


async def asyncio_detailed(
    id: str,
    *,
    client: AuthenticatedClient,
    body: MigrateBatchRequest,
) -> Response[MigrationBatchView | Problem]:
    """Moves one bounded batch of the framework's sessions running on revision `from` (optionally
    only those with the given labels) onto `to`, each as its own audited event (as
    `POST /v1/sessions/{id}/migrate`). Idempotent: moved sessions no longer run on `from`; give
    `next` as `cursor` for the next batch (it passes the refused ones), until it is null.

     With API keys on, needs a key of role `admin` or above.

    Args:
        id (str):
        body (MigrateBatchRequest): Body of `POST /v1/frameworks/{id}/migrate`: one bounded batch.
            Example: {'from': 1, 'label': ['room=3B'], 'limit': 100, 'to': 1}.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[MigrationBatchView | Problem]
    """

    kwargs = _get_kwargs(
        id=id,
        body=body,
    )

    response = await client.get_async_httpx_client().request(**kwargs)

    return _build_response(client=client, response=response)


async def asyncio(
    id: str,
    *,
    client: AuthenticatedClient,
    body: MigrateBatchRequest,
) -> MigrationBatchView | Problem | None:
    """Moves one bounded batch of the framework's sessions running on revision `from` (optionally
    only those with the given labels) onto `to`, each as its own audited event (as
    `POST /v1/sessions/{id}/migrate`). Idempotent: moved sessions no longer run on `from`; give
    `next` as `cursor` for the next batch (it passes the refused ones), until it is null.

     With API keys on, needs a key of role `admin` or above.

    Args:
        id (str):
        body (MigrateBatchRequest): Body of `POST /v1/frameworks/{id}/migrate`: one bounded batch.
            Example: {'from': 1, 'label': ['room=3B'], 'limit': 100, 'to': 1}.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        MigrationBatchView | Problem
    """

    return (
        await asyncio_detailed(
            id=id,
            client=client,
            body=body,
        )
    ).parsed
