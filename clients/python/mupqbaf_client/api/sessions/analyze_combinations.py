from http import HTTPStatus
from typing import Any
from urllib.parse import quote
from uuid import UUID

import httpx

from ... import errors
from ...client import AuthenticatedClient, Client
from ...models.combinations_request import CombinationsRequest
from ...models.combinations_response import CombinationsResponse
from ...models.problem import Problem
from ...types import Response


def _get_kwargs(
    id: UUID,
    *,
    body: CombinationsRequest,
) -> dict[str, Any]:
    headers: dict[str, Any] = {}

    _kwargs: dict[str, Any] = {
        "method": "post",
        "url": "/v1/sessions/{id}/analysis/combinations".format(
            id=quote(str(id), safe=""),
        ),
    }

    _kwargs["json"] = body.to_dict()

    headers["Content-Type"] = "application/json"

    _kwargs["headers"] = headers
    return _kwargs


def _parse_response(
    *, client: AuthenticatedClient | Client, response: httpx.Response
) -> CombinationsResponse | Problem | None:
    if response.status_code == 200:
        response_200 = CombinationsResponse.from_dict(response.json())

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
) -> Response[CombinationsResponse | Problem]:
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
    body: CombinationsRequest,
) -> Response[CombinationsResponse | Problem]:
    """Enumerates every activation pattern of the free arguments (default: every non-option,
    non-derived argument with a path to an option) under the session's preferences, base scores and
    semantics, and counts the selected options and ties. Requests above the server's pattern limit
    (`--max-patterns`, default 2^24) are refused with 422.

     With API keys on, needs a key of role `robot` or above.

    Args:
        id (UUID):
        body (CombinationsRequest): Body of `POST /v1/sessions/{id}/analysis/combinations`.
            Example: {'condition_on': ['T3'], 'vary': ['T2', 'T3', 'T4', 'T5', 'CG1', 'CR1']}.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[CombinationsResponse | Problem]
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
    id: UUID,
    *,
    client: AuthenticatedClient,
    body: CombinationsRequest,
) -> CombinationsResponse | Problem | None:
    """Enumerates every activation pattern of the free arguments (default: every non-option,
    non-derived argument with a path to an option) under the session's preferences, base scores and
    semantics, and counts the selected options and ties. Requests above the server's pattern limit
    (`--max-patterns`, default 2^24) are refused with 422.

     With API keys on, needs a key of role `robot` or above.

    Args:
        id (UUID):
        body (CombinationsRequest): Body of `POST /v1/sessions/{id}/analysis/combinations`.
            Example: {'condition_on': ['T3'], 'vary': ['T2', 'T3', 'T4', 'T5', 'CG1', 'CR1']}.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        CombinationsResponse | Problem
    """

    return sync_detailed(
        id=id,
        client=client,
        body=body,
    ).parsed


async def asyncio_detailed(
    id: UUID,
    *,
    client: AuthenticatedClient,
    body: CombinationsRequest,
) -> Response[CombinationsResponse | Problem]:
    """Enumerates every activation pattern of the free arguments (default: every non-option,
    non-derived argument with a path to an option) under the session's preferences, base scores and
    semantics, and counts the selected options and ties. Requests above the server's pattern limit
    (`--max-patterns`, default 2^24) are refused with 422.

     With API keys on, needs a key of role `robot` or above.

    Args:
        id (UUID):
        body (CombinationsRequest): Body of `POST /v1/sessions/{id}/analysis/combinations`.
            Example: {'condition_on': ['T3'], 'vary': ['T2', 'T3', 'T4', 'T5', 'CG1', 'CR1']}.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[CombinationsResponse | Problem]
    """

    kwargs = _get_kwargs(
        id=id,
        body=body,
    )

    response = await client.get_async_httpx_client().request(**kwargs)

    return _build_response(client=client, response=response)


async def asyncio(
    id: UUID,
    *,
    client: AuthenticatedClient,
    body: CombinationsRequest,
) -> CombinationsResponse | Problem | None:
    """Enumerates every activation pattern of the free arguments (default: every non-option,
    non-derived argument with a path to an option) under the session's preferences, base scores and
    semantics, and counts the selected options and ties. Requests above the server's pattern limit
    (`--max-patterns`, default 2^24) are refused with 422.

     With API keys on, needs a key of role `robot` or above.

    Args:
        id (UUID):
        body (CombinationsRequest): Body of `POST /v1/sessions/{id}/analysis/combinations`.
            Example: {'condition_on': ['T3'], 'vary': ['T2', 'T3', 'T4', 'T5', 'CG1', 'CR1']}.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        CombinationsResponse | Problem
    """

    return (
        await asyncio_detailed(
            id=id,
            client=client,
            body=body,
        )
    ).parsed
