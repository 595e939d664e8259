from http import HTTPStatus
from typing import Any, cast
from urllib.parse import quote
from uuid import UUID

import httpx

from ... import errors
from ...client import AuthenticatedClient, Client
from ...models.decision_view import DecisionView
from ...models.problem import Problem
from ...types import UNSET, Response, Unset


def _get_kwargs(
    id: UUID,
    *,
    explain: bool | Unset = UNSET,
    counterfactuals: bool | Unset = UNSET,
    next_: bool | Unset = UNSET,
    robustness: bool | Unset = UNSET,
    if_none_match: str | Unset = UNSET,
) -> dict[str, Any]:
    headers: dict[str, Any] = {}
    if not isinstance(if_none_match, Unset):
        headers["If-None-Match"] = if_none_match

    params: dict[str, Any] = {}

    params["explain"] = explain

    params["counterfactuals"] = counterfactuals

    params["next"] = next_

    params["robustness"] = robustness

    params = {k: v for k, v in params.items() if v is not UNSET and v is not None}

    _kwargs: dict[str, Any] = {
        "method": "get",
        "url": "/v1/sessions/{id}/decision".format(
            id=quote(str(id), safe=""),
        ),
        "params": params,
    }

    _kwargs["headers"] = headers
    return _kwargs


def _parse_response(
    *, client: AuthenticatedClient | Client, response: httpx.Response
) -> Any | DecisionView | Problem | None:
    if response.status_code == 200:
        response_200 = DecisionView.from_dict(response.json())

        return response_200

    if response.status_code == 304:
        response_304 = cast(Any, None)
        return response_304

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

    if response.status_code == 414:
        response_414 = Problem.from_dict(response.json())

        return response_414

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
) -> Response[Any | DecisionView | Problem]:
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
    explain: bool | Unset = UNSET,
    counterfactuals: bool | Unset = UNSET,
    next_: bool | Unset = UNSET,
    robustness: bool | Unset = UNSET,
    if_none_match: str | Unset = UNSET,
) -> Response[Any | DecisionView | Problem]:
    """The decision of the current state with every active argument's strength.

     With API keys on, needs a key of role `robot` or above.

    Args:
        id (UUID):
        explain (bool | Unset):
        counterfactuals (bool | Unset):
        next_ (bool | Unset):
        robustness (bool | Unset):
        if_none_match (str | Unset):

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[Any | DecisionView | Problem]
    """

    kwargs = _get_kwargs(
        id=id,
        explain=explain,
        counterfactuals=counterfactuals,
        next_=next_,
        robustness=robustness,
        if_none_match=if_none_match,
    )

    response = client.get_httpx_client().request(
        **kwargs,
    )

    return _build_response(client=client, response=response)


def sync(
    id: UUID,
    *,
    client: AuthenticatedClient,
    explain: bool | Unset = UNSET,
    counterfactuals: bool | Unset = UNSET,
    next_: bool | Unset = UNSET,
    robustness: bool | Unset = UNSET,
    if_none_match: str | Unset = UNSET,
) -> Any | DecisionView | Problem | None:
    """The decision of the current state with every active argument's strength.

     With API keys on, needs a key of role `robot` or above.

    Args:
        id (UUID):
        explain (bool | Unset):
        counterfactuals (bool | Unset):
        next_ (bool | Unset):
        robustness (bool | Unset):
        if_none_match (str | Unset):

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Any | DecisionView | Problem
    """

    return sync_detailed(
        id=id,
        client=client,
        explain=explain,
        counterfactuals=counterfactuals,
        next_=next_,
        robustness=robustness,
        if_none_match=if_none_match,
    ).parsed


async def asyncio_detailed(
    id: UUID,
    *,
    client: AuthenticatedClient,
    explain: bool | Unset = UNSET,
    counterfactuals: bool | Unset = UNSET,
    next_: bool | Unset = UNSET,
    robustness: bool | Unset = UNSET,
    if_none_match: str | Unset = UNSET,
) -> Response[Any | DecisionView | Problem]:
    """The decision of the current state with every active argument's strength.

     With API keys on, needs a key of role `robot` or above.

    Args:
        id (UUID):
        explain (bool | Unset):
        counterfactuals (bool | Unset):
        next_ (bool | Unset):
        robustness (bool | Unset):
        if_none_match (str | Unset):

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[Any | DecisionView | Problem]
    """

    kwargs = _get_kwargs(
        id=id,
        explain=explain,
        counterfactuals=counterfactuals,
        next_=next_,
        robustness=robustness,
        if_none_match=if_none_match,
    )

    response = await client.get_async_httpx_client().request(**kwargs)

    return _build_response(client=client, response=response)


async def asyncio(
    id: UUID,
    *,
    client: AuthenticatedClient,
    explain: bool | Unset = UNSET,
    counterfactuals: bool | Unset = UNSET,
    next_: bool | Unset = UNSET,
    robustness: bool | Unset = UNSET,
    if_none_match: str | Unset = UNSET,
) -> Any | DecisionView | Problem | None:
    """The decision of the current state with every active argument's strength.

     With API keys on, needs a key of role `robot` or above.

    Args:
        id (UUID):
        explain (bool | Unset):
        counterfactuals (bool | Unset):
        next_ (bool | Unset):
        robustness (bool | Unset):
        if_none_match (str | Unset):

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Any | DecisionView | Problem
    """

    return (
        await asyncio_detailed(
            id=id,
            client=client,
            explain=explain,
            counterfactuals=counterfactuals,
            next_=next_,
            robustness=robustness,
            if_none_match=if_none_match,
        )
    ).parsed
